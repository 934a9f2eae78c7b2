# Plug-ins (docs/extending.md): shared libraries with a user's models, references, controller
# types and analyses, loaded at run time by the `octane` program (or by a program of one's own).
# Included by the build and by the installed package (octaneConfig.cmake).
#
# octane's libraries are static archives. A plug-in does not link them (that would be a second
# copy of octane inside it): it is compiled with octane's headers and flags only
# (octane::plugin_api) and its octane symbols resolve to the program's, which exports all of
# them: the program links every octane library whole (each object file, used or not) with
# ENABLE_EXPORTS (-rdynamic).

# octane_enable_plugins(<executable> [LIBRARIES <octane targets>...])
# Makes <executable> a host of plug-ins: links the octane libraries whole-archive and exports
# their symbols. Without LIBRARIES: every octane library (what a plug-in may call).
function(octane_enable_plugins target)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  if(ARG_LIBRARIES)
    set(libraries ${ARG_LIBRARIES})
  elseif(DEFINED OCTANE_PLUGIN_HOST_LIBRARIES)  # the installed package
    set(libraries ${OCTANE_PLUGIN_HOST_LIBRARIES})
  else()  # the build tree
    get_property(all GLOBAL PROPERTY OCTANE_LIBRARIES)
    set(libraries "")
    foreach(lib IN LISTS all)
      get_target_property(type ${lib} TYPE)
      if(type STREQUAL "STATIC_LIBRARY")
        list(APPEND libraries ${lib})
      endif()
    endforeach()
  endif()
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  # One --whole-archive group ahead of the objects, each archive once (CMake's WHOLE_ARCHIVE
  # feature would wrap every repetition of an archive in the link line: duplicate symbols). The
  # archives' later, ordinary occurrences then add nothing; they bring the third-party libraries.
  set(group "")
  foreach(lib IN LISTS libraries)
    string(APPEND group " $<TARGET_FILE:${lib}>")
  endforeach()
  target_link_options(${target} PRIVATE "SHELL:-Wl,--whole-archive${group} -Wl,--no-whole-archive")
  target_link_libraries(${target} PRIVATE ${libraries} ${CMAKE_DL_LIBS})
endfunction()

# octane_add_plugin(<name> SOURCES <file>... [LIBRARIES <other libraries>...])
# A plug-in lib<name>.so (a MODULE library) from sources that define OCTANE_PLUGIN(registry)
# once (octane/experiments/harness/plugin.hpp); OCTANE_PLUGIN_NAME is <name>. LIBRARIES: other
# (shared or header-only) libraries the plug-in itself uses; never the octane libraries.
function(octane_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "octane_add_plugin(${name}): SOURCES is required")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  if(TARGET octane_plugin_api)
    target_link_libraries(${name} PRIVATE octane_plugin_api ${ARG_LIBRARIES})
  else()
    target_link_libraries(${name} PRIVATE octane::plugin_api ${ARG_LIBRARIES})
  endif()
  target_compile_definitions(${name} PRIVATE "OCTANE_PLUGIN_NAME=\"${name}\"")
  set_target_properties(${name} PROPERTIES PREFIX "lib" CXX_EXTENSIONS OFF
                        POSITION_INDEPENDENT_CODE ON)
endfunction()
