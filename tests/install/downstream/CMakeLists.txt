cmake_minimum_required(VERSION 3.22)
project(hudor_downstream LANGUAGES CXX)

find_package(hudor CONFIG REQUIRED)

add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE hudor::hudor)
target_compile_options(downstream PRIVATE -Wall -Wextra -Wpedantic -Werror)
# A robot of the downstream project's own, generated at build time by the installed codegen.
hudor_generate_robot(downstream URDF two_link.urdf TIPS tip NAME TwoLink NAMESPACE downstream
                     OUTPUT downstream/two_link.hpp)
