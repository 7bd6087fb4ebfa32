# hudor_generate_robot(<target>
#   URDF <file.urdf> TIPS <link> [<link>...] NAME <ClassName>
#   [NAMESPACE <ns>] OUTPUT <header path relative to the include dir>)
#
# Runs hudor-codegen at build time and adds the generated header to <target>'s include path.
# Example: hudor_generate_robot(my_app URDF robots/arm.urdf TIPS tool0 NAME MyArm
#                               NAMESPACE my::robots OUTPUT my/robots/my_arm.hpp)
function(hudor_generate_robot target)
  cmake_parse_arguments(ARG "" "URDF;NAME;NAMESPACE;OUTPUT" "TIPS" ${ARGN})
  foreach(required URDF NAME OUTPUT TIPS)
    if(NOT ARG_${required})
      message(FATAL_ERROR "hudor_generate_robot(${target}): missing ${required}")
    endif()
  endforeach()
  if(TARGET hudor::hudor-codegen)
    set(codegen hudor::hudor-codegen)
  elseif(TARGET hudor-codegen)
    set(codegen hudor-codegen)
  else()
    message(FATAL_ERROR "hudor_generate_robot(${target}): the hudor-codegen executable is not available")
  endif()
  get_filename_component(urdf "${ARG_URDF}" ABSOLUTE)
  set(include_dir "${CMAKE_CURRENT_BINARY_DIR}/${target}_hudor_generated")
  set(out "${include_dir}/${ARG_OUTPUT}")
  list(JOIN ARG_TIPS "," tips)
  set(ns_args)
  if(ARG_NAMESPACE)
    set(ns_args --namespace ${ARG_NAMESPACE})
  endif()
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${include_dir}"
    COMMAND ${codegen} --urdf "${urdf}" --tips "${tips}" --name ${ARG_NAME} ${ns_args} --out "${out}"
    DEPENDS "${urdf}" ${codegen}
    COMMENT "hudor-codegen: ${ARG_NAME} from ${ARG_URDF}"
    VERBATIM)
  string(MAKE_C_IDENTIFIER "${target}_${ARG_NAME}_codegen" gen_target)
  add_custom_target(${gen_target} DEPENDS "${out}")
  add_dependencies(${target} ${gen_target})
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE "${include_dir}")
  else()
    target_include_directories(${target} PUBLIC "${include_dir}")
  endif()
endfunction()
