#pragma once
/// @file
/// The one header a plug-in includes to register its types with the `octane` program (or any
/// program built with octane_enable_plugins): a shared library made by the CMake function
/// octane_add_plugin(<name> SOURCES ...) from sources that define, once,
/// @code
///   #include "octane/experiments/harness/plugin.hpp"
///
///   OCTANE_PLUGIN(registry) {
///     registry.addModel("quadrotor", [](octane::experiments::ConfigNode& table) { ... }, help);
///     registry.addController("my_mpc", ...);
///   }
/// @endcode
/// The macro defines the entry point `octane_plugin_register` (called once, with the program's
/// registry, when the plug-in is loaded; plugin_loader.hpp) and the ABI stamp
/// `octane_plugin_abi`, a string in the ELF section `.octane_plugin_abi` that the loader reads
/// from the file before loading it: the octane version and everything that must agree between
/// the program and the plug-in for one to call the other (the C++ ABI of g++ and libstdc++,
/// Eigen's version, alignment and vector instructions). A plug-in whose stamp differs is refused
/// with the fields that differ; docs/extending.md.

#include <Eigen/Core>

#include "octane/experiments/harness/registry.hpp"
#include "octane/experiments/harness/version.hpp"

#define OCTANE_PLUGIN_STR_(x) #x
#define OCTANE_PLUGIN_STR(x) OCTANE_PLUGIN_STR_(x)

/// Eigen's highest enabled vector instruction set (what -march changes in Eigen's code).
#if defined(EIGEN_VECTORIZE_AVX512)
#define OCTANE_PLUGIN_EIGEN_SIMD "avx512"
#elif defined(EIGEN_VECTORIZE_AVX2)
#define OCTANE_PLUGIN_EIGEN_SIMD "avx2"
#elif defined(EIGEN_VECTORIZE_AVX)
#define OCTANE_PLUGIN_EIGEN_SIMD "avx"
#elif defined(EIGEN_VECTORIZE_SSE4_2)
#define OCTANE_PLUGIN_EIGEN_SIMD "sse4.2"
#elif defined(EIGEN_VECTORIZE_SSE2)
#define OCTANE_PLUGIN_EIGEN_SIMD "sse2"
#elif defined(EIGEN_VECTORIZE)
#define OCTANE_PLUGIN_EIGEN_SIMD "other"
#else
#define OCTANE_PLUGIN_EIGEN_SIMD "none"
#endif

#if defined(_GLIBCXX_DEBUG)
#define OCTANE_PLUGIN_GLIBCXX_DEBUG "1"
#else
#define OCTANE_PLUGIN_GLIBCXX_DEBUG "0"
#endif

/// The plug-in's name in messages and listings (octane_add_plugin defines it as its <name>).
#ifndef OCTANE_PLUGIN_NAME
#define OCTANE_PLUGIN_NAME ""
#endif

/// The ABI stamp of this translation unit: "key=value" fields separated by ';'. Every field but
/// `name` must equal the program's (octane::experiments::programPluginAbi(), plugin_loader.hpp).
// clang-format off
#define OCTANE_PLUGIN_ABI_STAMP                                                                    \
  "octane-plugin-abi=1"                                                                            \
  ";octane=" OCTANE_VERSION_STRING                                                                 \
  ";gxx_abi=" OCTANE_PLUGIN_STR(__GXX_ABI_VERSION)                                                 \
  ";cxx11_abi=" OCTANE_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI)                                          \
  ";glibcxx_debug=" OCTANE_PLUGIN_GLIBCXX_DEBUG                                                    \
  ";eigen=" OCTANE_PLUGIN_STR(EIGEN_WORLD_VERSION) "." OCTANE_PLUGIN_STR(EIGEN_MAJOR_VERSION)      \
      "." OCTANE_PLUGIN_STR(EIGEN_MINOR_VERSION)                                                   \
  ";eigen_max_align_bytes=" OCTANE_PLUGIN_STR(EIGEN_MAX_ALIGN_BYTES)                               \
  ";eigen_max_static_align_bytes=" OCTANE_PLUGIN_STR(EIGEN_MAX_STATIC_ALIGN_BYTES)                 \
  ";eigen_simd=" OCTANE_PLUGIN_EIGEN_SIMD                                                          \
  ";name=" OCTANE_PLUGIN_NAME
// clang-format on

/// Defines the plug-in's entry point; the braces that follow are its body, `registry` the
/// program's octane::experiments::ExperimentRegistry&. Use it once per plug-in.
#define OCTANE_PLUGIN(registry)                                                          \
  extern "C" __attribute__((visibility("default"), used, section(".octane_plugin_abi"))) \
  const char octane_plugin_abi[] = OCTANE_PLUGIN_ABI_STAMP;                              \
  extern "C" __attribute__((visibility("default"))) void octane_plugin_register(         \
      ::octane::experiments::ExperimentRegistry& registry);                              \
  extern "C" void octane_plugin_register(::octane::experiments::ExperimentRegistry& registry)
