# hudor-eval: the paper's evaluation protocol (10 object starts) for open-loop replay and trained
# residual policies, in the task's MuJoCo scene or, through the ROS bridge, on the robot.
hudor_add_sim_app(hudor-eval SOURCES main.cpp ROBOT)
