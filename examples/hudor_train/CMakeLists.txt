# hudor-train: online residual RL with the object-oriented (or an OT) reward in the task's MuJoCo scene.
hudor_add_sim_app(hudor-train SOURCES main.cpp)
