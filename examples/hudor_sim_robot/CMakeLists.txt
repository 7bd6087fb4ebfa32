# hudor-sim-robot: a task's MuJoCo scene behind the real drivers' ROS topics (needs hudor::ros).
if(TARGET hudor::ros)
  hudor_add_sim_app(hudor-sim-robot SOURCES main.cpp ROBOT)
endif()
