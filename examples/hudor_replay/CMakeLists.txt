# hudor-replay: a demonstration retargeted and replayed open loop in the task's MuJoCo scene.
hudor_add_sim_app(hudor-replay SOURCES main.cpp)
