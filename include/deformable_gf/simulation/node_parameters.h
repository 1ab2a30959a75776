// The deformable_sim node's parameters as one tree (its private namespace, or the YAML
// file a launch loads into it), read without ROS: every name, default, unit and range is
// checked here once, and a wrong value is refused naming the parameter.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "deformable_gf/contact/haptic_renderer.h"
#include "deformable_gf/simulation/simulation_config.h"
#include "deformable_gf/simulation/tool_specs.h"

namespace deformable_gf {

struct NodeParameters {
  SimulationConfig simulation;     ///< validated (SimulationConfig::validate)
  HapticRenderOptions haptic;      ///< safety limits, blending, staleness of the haptic loop
  double max_extrapolation = 0;    ///< ~haptic_max_extrapolation [m]; 0: the model's mean edge length
  std::string model_path;          ///< empty: the embedded default model (or the zones)
  std::string zones_path;          ///< ~zones: a zone file (multizone object) instead of a model
  double zone_update_rate = 2;     ///< [Hz] how often the zones' frames are read (0: once)
  std::string frame_id = "deformable_object";
  std::string cost_model_file;     ///< empty: not given (cost_model_path picks one under ROS_HOME)
  double publish_rate = 30, contact_rate = 100, haptic_rate = 1000, tf_timeout = 0.5;
  bool broadcast_tool_frames = true, solve_on_pose = false;
  int blas_threads = 1;
  std::vector<ToolSpec> tools;              ///< also in simulation.tools, in the same order
  std::vector<std::string> tool_problems;   ///< entries of ~tools left out, and why
  std::vector<std::string> unknown;         ///< parameters nothing reads (a misspelling?)
};

/// Reads `params` (a map; a missing or null entry takes its default). Throws
/// std::invalid_argument "parameter ~<name> ..." for a value of the wrong type or out of
/// range; a bad ~tools entry is left out and reported in tool_problems instead.
/// `resolve` maps package:// URIs of URDF meshes to files.
NodeParameters read_node_parameters(const YAML::Node& params, const PathResolver& resolve = {});

/// `path` with a leading models:// replaced by `models_dir` (the package's models folder:
/// where the default model is); any other path unchanged.
std::string resolve_models_path(const std::string& path, const std::string& models_dir);

/// The embedded default model: installed in the package's share folder `share_dir`
/// (models/nodule.h5), if it is there; else `built`, the build's output (a devel space,
/// where the package's folder is the source tree).
std::string default_model_file(const std::string& share_dir, const std::string& built);

/// `p.model_path` (empty: `default_model`) and `p.zones_path` with models:// resolved to
/// the folder of `default_model`, where the examples' zones are too.
void resolve_model_paths(NodeParameters& p, const std::string& default_model);

/// The cost model files' path (SimulationConfig::load_cost_models): ~cost_model_file, or
/// deformable_gf_cost_model in ROS's home for such files, `ros_home` ($ROS_HOME), else
/// `home`/.ros ($HOME), else /tmp/.ros; either may be null (unset).
std::string cost_model_path(const NodeParameters& p, const char* ros_home, const char* home);

}  // namespace deformable_gf
