# hudor-train: online residual RL with the object-oriented (or an OT) reward in the task's MuJoCo
# scene or, through the ROS bridge, on the robot.
hudor_add_sim_app(hudor-train SOURCES main.cpp ROBOT)
# With hudor::mpi, hudor-train --mpi runs on MPI ranks (mpirun -np P hudor-train --mpi ...).
if(TARGET hudor-train AND TARGET hudor::mpi)
  target_link_libraries(hudor-train PRIVATE hudor::mpi)
  target_compile_definitions(hudor-train PRIVATE HUDOR_WITH_MPI)
endif()
