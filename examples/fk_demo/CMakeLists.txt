if(EXISTS ${PROJECT_SOURCE_DIR}/include/hudor/robots/jaco_allegro.hpp)
  hudor_add_app(hudor-fk-demo SOURCES main.cpp)
endif()
