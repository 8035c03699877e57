// Lights: what a user relights with, as given in a lights JSON file or from Python, converted to
// the core frame on the way in. Colour is linear RGB; intensity scales it (the seed's
// Property 1). A "unit" light is the capture's own (manifest unit_light).
#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sphere/world_frame.h"

namespace plenillum {

enum class LightType { directional, point, spot, projector, area, environment };

std::string to_string(LightType type);

struct Light {
  LightType type = LightType::directional;
  Vec3 direction{0, 1, 0};  // core frame, unit, from the scene towards the light (directional)
  Vec3 position{0, 0, 0};   // core frame (positional lights)
  std::array<float, 3> color{1, 1, 1};
  double intensity = 1;

  std::array<float, 3> radiance() const {  // colour × intensity, per channel
    return {float(color[0] * intensity), float(color[1] * intensity), float(color[2] * intensity)};
  }
};

// Parses a JSON list of lights given in `frame`'s coordinates. Errors name `source`, the light's
// index and the field.
std::vector<Light> parse_lights(const nlohmann::json& j, const WorldFrame& frame,
                                const std::string& source);
std::vector<Light> read_lights_file(const std::filesystem::path& path, const WorldFrame& frame);

// A directional light towards `dir_renderer` (renderer coordinates) of the given colour.
Light directional_light(const WorldFrame& frame, Vec3 dir_renderer, std::array<float, 3> color,
                        double intensity = 1);

}  // namespace plenillum
