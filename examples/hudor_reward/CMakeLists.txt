hudor_add_app(hudor-reward SOURCES main.cpp)
