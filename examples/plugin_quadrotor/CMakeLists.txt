# A plug-in outside the octane tree: a planar quadrotor model (written once on a templated
# scalar, derivatives by autodiff), its hover reference, a PD controller type and a tilt metric,
# for experiment files run by the installed `octane` program (docs/extending.md):
#   cmake -S examples/plugin_quadrotor -B build-quadrotor -DCMAKE_PREFIX_PATH=<octane prefix>
#   cmake --build build-quadrotor            # -> build-quadrotor/libquadrotor.so
#   octane run examples/plugin_quadrotor/quadrotor.toml --plugin build-quadrotor/libquadrotor.so
# QUADROTOR_MASS (kg) is the default of [model] mass, a build option to show that a rebuilt
# plug-in gives new sweep points.
cmake_minimum_required(VERSION 3.25)
project(octane_plugin_quadrotor LANGUAGES CXX)

find_package(octane 0.1 REQUIRED)

set(QUADROTOR_MASS "0.5" CACHE STRING "Default mass of the quadrotor model (kg)")
octane_add_plugin(quadrotor SOURCES quadrotor.cpp)
target_compile_definitions(quadrotor PRIVATE QUADROTOR_MASS=${QUADROTOR_MASS})
