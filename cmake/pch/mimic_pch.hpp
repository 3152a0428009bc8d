// Precompiled once per build (cmake/MimicPch.cmake) and reused by every C++ target that links
// mimic_core: the headers nearly every file of mimic parses (the runtime with yaml-cpp, spdlog and
// CLI11 behind it, the generated messages, Eigen). Only a build-time cache: every file still
// includes what it uses (the fuzz preset builds without it).
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/runtime.hpp"
#include "mimic/msg/all.hpp"
#if __has_include(<Eigen/Dense>)
#include <Eigen/Dense>
#endif
