add_subdirectory(blas)
add_subdirectory(riccati)
add_subdirectory(sundials)
add_subdirectory(qp)
add_subdirectory(sparse)
add_subdirectory(ipopt)
add_subdirectory(nlopt)
add_subdirectory(dense_qp)

# Builds without each optional adapter (build_without_adapter.sh): the project configured afresh
# in the build tree with -DOCTANE_WITH_<NAME>=OFF, the stub built with only the libraries its
# check program (tests/solvers/<adapter>/unavailable_check.cpp) links, and the check run: the
# adapter says that its library is not available in this build.
set(octane_without_args -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}
    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DOCTANE_WARNINGS_AS_ERRORS=${OCTANE_WARNINGS_AS_ERRORS})
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND octane_without_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
set(octane_optional_names nlopt suitesparse sundials)
set(octane_optional_adapters nlopt sparse sundials)
foreach(name adapter IN ZIP_LISTS octane_optional_names octane_optional_adapters)
  add_test(NAME ${name}_unavailable_build
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_without_adapter.sh ${adapter}
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/without_${adapter}
            ${octane_without_args})
  set_tests_properties(${name}_unavailable_build PROPERTIES TIMEOUT 900 LABELS optional)
endforeach()
