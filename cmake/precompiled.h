// Headers every translation unit of a library parses, compiled once per library
// (MECHSEARCH_PRECOMPILED_HEADERS). Each is included only where the target can see it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#if __has_include(<Eigen/Core>)
#include <Eigen/Core>
#include <Eigen/Geometry>
#endif
#if __has_include(<opencv2/core.hpp>)
#include <opencv2/core.hpp>
#endif
#if __has_include(<mujoco/mujoco.h>)
#include <mujoco/mujoco.h>
#endif
