# hudor-bc-train: the offline behaviour-cloning baselines of Table I (VQ-BeT, point-cloud BC) from simulated demonstrations.
hudor_add_sim_app(hudor-bc-train SOURCES main.cpp)
