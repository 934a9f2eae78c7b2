# A driver that lives outside the octane tree and uses the installed package:
#   cmake -S examples/external_driver -B build-driver -DCMAKE_PREFIX_PATH=<octane install prefix>
cmake_minimum_required(VERSION 3.25)
project(octane_external_driver LANGUAGES CXX)

find_package(octane 0.1 REQUIRED)

add_executable(external_driver main.cpp)
target_link_libraries(external_driver PRIVATE octane::octane)
target_compile_features(external_driver PRIVATE cxx_std_20)
