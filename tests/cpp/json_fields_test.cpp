// JsonFields, the one strict JSON field reader, and the three files read through it (lights,
// capture manifests, light-field indexes): every unknown key is an error naming the key and the
// file, with the nearest known key when one is close.
#include "util/json_fields.h"

#include <gtest/gtest.h>

#include <fstream>

#include "capture/lightfield.h"
#include "error_text.h"
#include "capture/manifest.h"
#include "light/lights.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

using nlohmann::json;

TEST(JsonFields, TypedReadsNameTheSourceAndTheDottedPath) {
  json j = json::parse(R"({"a": {"n": 3.5, "v": [1, 2], "s": ""}, "k": 7})");
  JsonFields top(j, "f.json");
  EXPECT_EQ(top.integer("k", 0, 10, "must be 0..10"), 7);
  JsonFields a = top.object("a");
  EXPECT_EQ(a.number("n", "must be a number"), 3.5);
  EXPECT_EQ(a.number_or("missing", 0.25, 0, 1), 0.25);
  EXPECT_CONTAINS(error_of([&] { a.number_or("n", 0, 0, 1); }),
                  "f.json: field \"a.n\" must be a number in [0, 1]");
  EXPECT_CONTAINS(error_of([&] { a.array3("v"); }),
                  "f.json: field \"a.v\" must be an array of 3 finite numbers");
  EXPECT_CONTAINS(error_of([&] { a.string("s", false); }), "field \"a.s\" must be a non-empty string");
  EXPECT_CONTAINS(error_of([&] { a.boolean("b"); }), "field \"a.b\" is missing");
  EXPECT_CONTAINS(error_of([&] { top.integer("k", 0, 5, "must be 0..5"); }), "must be 0..5");
  EXPECT_CONTAINS(error_of([&] { JsonFields(json::array(), "g.json"); }),
                  "g.json: must be a JSON object");
}

TEST(JsonFields, UnknownKeysAreRejectedWithTheNearestKnownOne) {
  json j = json::parse(R"({"type": "x", "intesity": 2})");
  JsonFields f(j, "l.json");
  f.string("type");
  f.number_or("intensity", 1, 0, 10);  // absent: the default, for now
  std::string e = error_of([&] { f.reject_unknown(); });
  EXPECT_CONTAINS(e, "l.json: field \"intesity\" is not a field this reader knows");
  EXPECT_CONTAINS(e, "did you mean \"intensity\"?");
  f.allow({"intesity"});
  EXPECT_NO_THROW(f.reject_unknown());
  const json k = json::parse(R"({"zzz": 1})");  // JsonFields keeps a reference: not a temporary
  JsonFields g(k, "m.json");
  g.has("type");
  e = error_of([&] { g.reject_unknown(); });
  EXPECT_CONTAINS(e, "field \"zzz\"");
  EXPECT_EQ(e.find("did you mean"), std::string::npos) << e;
}

TEST(JsonFields, AMisspeltLightFieldIsAnErrorNamingTheKeyAndTheFile) {
  TempFolder dir("json-lights");
  const auto file = dir.path / "lights.json";
  std::ofstream(file) << R"([{"type": "directional", "direction": [0, 1, 0]},
                             {"type": "directional", "direction": [0, 1, 0], "intesity": 3}])";
  std::string e = error_of([&] { read_lights_file(file, WorldFrame{}); });
  EXPECT_CONTAINS(e, file.string() + ": light 1: field \"intesity\"");
  EXPECT_CONTAINS(e, "did you mean \"intensity\"?");
  // A key valid for one type is unknown for another: a directional light has no position.
  e = error_of([&] {
    parse_lights(json::parse(R"([{"type": "directional", "direction": [0, 1, 0],
                                  "position": [0, 0, 0]}])"), WorldFrame{}, "l");
  });
  EXPECT_CONTAINS(e, "light 0: field \"position\"");
  e = error_of([&] {
    parse_lights(json::parse(R"({"frame": "povray", "light": []})"), WorldFrame{}, "w.json");
  });
  EXPECT_CONTAINS(e, "w.json");
  // Every documented field of every type is accepted.
  EXPECT_EQ(parse_lights(json::parse(R"([
      {"type": "directional", "direction": [0, 1, 0], "color": [1, 1, 1], "intensity": 2},
      {"type": "point", "position": [0, 1, 0], "falloff": "povray_fade", "fade_distance": 2,
       "fade_power": 1, "color": [1, 0, 0], "intensity": 1},
      {"type": "spot", "position": [0, 1, 0], "point_at": [0, 0, 0], "cone_angle": 20,
       "blend": 0.1, "tightness": 1},
      {"type": "projector", "position": [0, 1, 0], "axis": [0, -1, 0], "image": "s.png",
       "fov": 30, "up": [0, 0, 1]},
      {"type": "area", "position": [0, 1, 0], "shape": "disk", "radius": 0.2,
       "normal": [0, -1, 0], "samples": 4},
      {"type": "environment", "image": "e.exr", "rotation": [0, 90, 0]}])"),
                         WorldFrame{}, "all.json")
                .size(),
            6u);
}

TEST(JsonFields, ManifestsAndLightFieldIndexesRejectUnknownKeys) {
  Manifest m;
  m.renderer = "povray";
  m.world_frame = povray_frame();
  m.camera.model = "equirect";
  m.camera.look_at = {0, 0, 1};
  m.width = 8;
  m.height = 4;
  m.grid = {2, 4, GridLayout::fejer};
  m.frames = frame_entries_for_grid(SphereGrid(m.grid), m.world_frame);
  json j = manifest_to_json(m);
  EXPECT_NO_THROW(manifest_from_json(j, "ok.json"));
  j["camera"]["fov"] = 60;
  EXPECT_CONTAINS(error_of([&] { manifest_from_json(j, "cap/manifest.json"); }),
                  "cap/manifest.json: field \"camera.fov\" is not a field");
  j = manifest_to_json(m);
  j["frames"][2]["skiped"] = true;
  EXPECT_CONTAINS(error_of([&] { manifest_from_json(j, "cap/manifest.json"); }),
                  "field \"frames[2].skiped\" is not a field this reader knows (did you mean "
                  "\"skipped\"?)");

  TwoPlaneGeometry g;
  g.center = {0, 0, -2};
  g.forward = {0, 0, 1};
  g.views_s = g.views_t = 2;
  g.extent_s = g.extent_t = 0.5;
  g.width = 8;
  g.height = 6;
  json lf = light_field_to_json(make_light_field(g, false, "pif"));
  EXPECT_NO_THROW(light_field_from_json(lf, "lf.json"));
  lf["views"][3]["eyes"] = lf["views"][3]["eye"];
  EXPECT_CONTAINS(error_of([&] { light_field_from_json(lf, "lf/lightfield.json"); }),
                  "lf/lightfield.json: field \"views[3].eyes\"");
}

}  // namespace
}  // namespace plenillum
