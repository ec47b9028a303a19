# recoil_add_plugin(<name> KIND <disturbance|trigger|controller|policy> SOURCES <files...>)
# Builds a recoil plugin library named <kind>_<name>.so, the file name the
# host looks for when a scenario asks for plugin <name> of that kind.
function(recoil_add_plugin name)
  cmake_parse_arguments(ARG "" "KIND;OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(NOT ARG_KIND MATCHES "^(disturbance|trigger|controller|policy)$")
    message(FATAL_ERROR "recoil_add_plugin(${name}): KIND must be disturbance, trigger, controller or policy")
  endif()
  set(target ${ARG_KIND}_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE recoil::sdk)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(TARGET recoil_plugins AND NOT ARG_OUTPUT_DIRECTORY)  # a first-party plugin: `recoil` depends on it
    add_dependencies(recoil_plugins ${target})
    install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/recoil/plugins)
  endif()
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  elseif(DEFINED RECOIL_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RECOIL_PLUGIN_OUTPUT_DIR})
  endif()
endfunction()
