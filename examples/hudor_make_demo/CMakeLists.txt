# hudor-make-demo: a simulated human demonstration of one task.
hudor_add_sim_app(hudor-make-demo SOURCES main.cpp)
