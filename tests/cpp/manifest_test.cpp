// manifest.json: round trips, frame naming and directions, the unshadowed pass (version 2), and
// one clear error per bad field.
#include "capture/manifest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Manifest sample_manifest() {
  Manifest m;
  m.renderer = "povray";
  m.renderer_version = "3.7.0.10";
  m.world_frame = povray_frame();
  m.camera.model = "cylindrical";
  m.camera.eye = {0, 1.5, -3};
  m.camera.look_at = {0, 1, 0};
  m.camera.vertical_fov_deg = 70;
  m.width = 32;
  m.height = 16;
  m.grid = {3, 4, GridLayout::fejer};
  m.frames = frame_entries_for_grid(SphereGrid(m.grid), m.world_frame);
  m.frames[5].skipped = true;
  m.frames[5].skip_reason = "probe render was black";
  m.depth_file = "depth.exr";
  m.sampler = {{"quality", 9}, {"antialias", false}};
  return m;
}

std::string error_of(const json& j) {
  try {
    manifest_from_json(j, "capture/manifest.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

template <class F>
std::string error_of_call(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_ERROR(j, text)                                         \
  do {                                                                \
    std::string msg_ = error_of(j);                                   \
    EXPECT_NE(msg_.find(text), std::string::npos) << "got: " << msg_; \
  } while (0)

TEST(Manifest, JsonRoundTripKeepsEveryField) {
  Manifest m = sample_manifest();
  json j = manifest_to_json(m);
  EXPECT_EQ(j["format"], "plenillum-capture");
  EXPECT_EQ(j["version"], 1);
  Manifest back = manifest_from_json(json::parse(j.dump()), "mem");
  EXPECT_EQ(back.renderer, "povray");
  EXPECT_EQ(back.renderer_version, "3.7.0.10");
  EXPECT_EQ(back.world_frame.name, "povray");
  EXPECT_EQ(back.camera.model, "cylindrical");
  EXPECT_EQ(back.camera.eye.z, -3);
  EXPECT_EQ(back.camera.vertical_fov_deg, 70);
  EXPECT_EQ(back.width, 32);
  EXPECT_EQ(back.height, 16);
  EXPECT_EQ(back.grid.n_theta, 3);
  EXPECT_EQ(back.grid.n_phi, 4);
  EXPECT_EQ(back.grid.layout, GridLayout::fejer);
  ASSERT_EQ(back.frames.size(), 12u);
  EXPECT_TRUE(back.frames[5].skipped);
  EXPECT_EQ(back.frames[5].skip_reason, "probe render was black");
  EXPECT_FALSE(back.frames[4].skipped);
  EXPECT_EQ(back.frames[7].file, "frame_0007.exr");
  EXPECT_EQ(back.frames[7].direction.x, m.frames[7].direction.x);  // doubles survive exactly
  EXPECT_EQ(back.depth_file.value(), "depth.exr");
  EXPECT_EQ(back.unit_light.strength, 1);
  EXPECT_EQ(back.sampler["quality"], 9);
  EXPECT_EQ(manifest_to_json(back), j);
}

TEST(Manifest, FrameNamesHaveAtLeastFourDigits) {
  SphereGrid big({100, 101, GridLayout::gauss_legendre});
  auto frames = frame_entries_for_grid(big, povray_frame());
  EXPECT_EQ(frames[0].file, "frame_0000.exr");
  EXPECT_EQ(frames[42].file, "frame_0042.exr");
  EXPECT_EQ(frames[10099].file, "frame_10099.exr");
  EXPECT_EQ(frames[10099].index, 10099);
}

TEST(Manifest, FrameDirectionsAreInTheRendererFrame) {
  SphereGrid grid({4, 6, GridLayout::fejer});
  auto blender = frame_entries_for_grid(grid, blender_frame());
  for (int i = 0; i < grid.size(); ++i) {
    double t = (i / 6 + 0.5) * M_PI / 4, p = 2 * M_PI * (i % 6) / 6;
    // Core (sinθcosφ, cosθ, sinθsinφ); Blender: core = (x, z, −y), so blender = (x, −z, y).
    EXPECT_NEAR(blender[i].direction.x, std::sin(t) * std::cos(p), 1e-12);
    EXPECT_NEAR(blender[i].direction.y, -std::sin(t) * std::sin(p), 1e-12);
    EXPECT_NEAR(blender[i].direction.z, std::cos(t), 1e-12);
  }
}

TEST(Manifest, ErrorsNameTheFileAndField) {
  json good = manifest_to_json(sample_manifest());
  EXPECT_EQ(error_of(good), "(no error)");

  json j = good;
  j["grid"]["n_theta"] = -2;
  EXPECT_EQ(error_of(j),
            "capture/manifest.json: field \"grid.n_theta\" must be a positive integer");
  j["grid"]["n_theta"] = "3";
  EXPECT_ERROR(j, "field \"grid.n_theta\" must be a positive integer");
  j["grid"]["n_theta"] = 3.5;
  EXPECT_ERROR(j, "field \"grid.n_theta\" must be a positive integer");
  j["grid"].erase("n_theta");
  EXPECT_ERROR(j, "field \"grid.n_theta\" is missing");

  j = good;
  j["version"] = 4;
  EXPECT_ERROR(j, "unsupported manifest version 4 (this build reads 1..3)");
  j["version"] = 0;
  EXPECT_ERROR(j, "unsupported manifest version 0 (this build reads 1..3)");
  j = good;
  j["format"] = "something-else";
  EXPECT_ERROR(j, "field \"format\" must be \"plenillum-capture\"");
  j = good;
  j["image"]["width"] = 0;
  EXPECT_ERROR(j, "field \"image.width\" must be an integer in 1..65536");
  j = good;
  j["camera"]["model"] = "fisheye";
  EXPECT_ERROR(j, "field \"camera.model\" must be one of equirect");
  j = good;
  j["camera"]["eye"] = {1, 2};
  EXPECT_ERROR(j, "field \"camera.eye\" must be an array of 3 finite numbers");
  j = good;
  j["camera"]["look_at"] = j["camera"]["eye"];
  EXPECT_ERROR(j, "field \"camera.look_at\" must differ from camera.eye");
  j = good;
  j["world_frame"] = "maya";
  EXPECT_ERROR(j, "unknown world frame 'maya'");
  j = good;
  j["renderer"].erase("name");
  EXPECT_ERROR(j, "field \"renderer.name\" is missing");
  j = good;
  j["unit_light"]["strength"] = 0;
  EXPECT_ERROR(j, "field \"unit_light.strength\" must be a positive number");
  j = good;
  j["sampler"] = 3;
  EXPECT_ERROR(j, "field \"sampler\" must be a JSON object");
  j = good;
  j["depth_file"] = "/abs/depth.exr";
  EXPECT_ERROR(j, "field \"depth_file\" must be relative to the capture folder");
  j = good;
  j["grid"]["layout"] = "spiral";
  EXPECT_ERROR(j, "unknown grid layout 'spiral'");
}

TEST(Manifest, FramesMustMatchTheGrid) {
  json good = manifest_to_json(sample_manifest());
  json j = good;
  j["frames"].erase(j["frames"].size() - 1);
  EXPECT_ERROR(j, "field \"frames\" has 11 entries but the 3x4 grid has 12 directions");
  j = good;
  std::swap(j["frames"][2], j["frames"][3]);
  EXPECT_ERROR(j, "field \"frames[2].index\" is 3 but frames must be listed in grid order");
  j = good;
  j["frames"][6]["direction"][0] = j["frames"][6]["direction"][0].get<double>() + 1e-4;
  std::string msg = error_of(j);
  EXPECT_NE(msg.find("field \"frames[6].direction\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("grid direction 6 (row 1, column 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("povray frame"), std::string::npos) << msg;
  j = good;  // within the tolerance is fine
  j["frames"][6]["direction"][0] = j["frames"][6]["direction"][0].get<double>() + 5e-7;
  EXPECT_EQ(error_of(j), "(no error)");
  j = good;
  j["frames"][6]["file"] = j["frames"][7]["file"];
  EXPECT_ERROR(j,
               "field \"frames[7].file\" names \"frame_0007.exr\", which frames[6] already uses");
  j = good;
  j["frames"][1]["file"] = "../elsewhere.exr";
  EXPECT_ERROR(j, "field \"frames[1].file\" must stay inside the capture folder");
  j = good;
  j["frames"][5].erase("skip_reason");
  EXPECT_ERROR(j, "field \"frames[5].skip_reason\" is missing");
  j = good;
  j["frames"][4] = 17;
  EXPECT_ERROR(j, "field \"frames[4]\" must be a JSON object");
}

// A manifest with the unshadowed pass: every frame's twin named beside it, one skipped.
Manifest manifest_with_unshadowed() {
  Manifest m = sample_manifest();
  add_unshadowed_entries(m.frames);
  m.frames[5].unshadowed->skipped = true;
  m.frames[5].unshadowed->skip_reason = "probe: black";
  return m;
}

TEST(Manifest, UnshadowedPassRoundTripsAsVersion2) {
  Manifest m = manifest_with_unshadowed();
  ASSERT_TRUE(m.has_unshadowed());
  EXPECT_EQ(m.frames[7].unshadowed->file, "unshadowed_0007.exr");
  json j = manifest_to_json(m);
  EXPECT_EQ(j["version"], 2);
  EXPECT_EQ(j["frames"][7]["unshadowed"], json({{"file", "unshadowed_0007.exr"}}));
  EXPECT_EQ(
      j["frames"][5]["unshadowed"],
      json({{"file", "unshadowed_0005.exr"}, {"skipped", true}, {"skip_reason", "probe: black"}}));
  Manifest back = manifest_from_json(json::parse(j.dump()), "mem");
  EXPECT_EQ(back.version, 2);
  ASSERT_TRUE(back.has_unshadowed());
  FramePassFile twin = frame_pass_file(back, 5, FramePass::unshadowed);
  EXPECT_EQ(twin.file, "unshadowed_0005.exr");
  EXPECT_TRUE(twin.skipped);
  EXPECT_EQ(twin.skip_reason, "probe: black");
  EXPECT_FALSE(frame_pass_file(back, 4, FramePass::unshadowed).skipped);
  EXPECT_EQ(frame_pass_file(back, 4, FramePass::shadowed).file, "frame_0004.exr");
  EXPECT_EQ(manifest_to_json(back), j);
  // The pass-less meta a .pif keeps is unchanged by it.
  json meta = manifest_meta(back);
  EXPECT_FALSE(meta.contains("frames"));
  EXPECT_EQ(meta, manifest_meta(sample_manifest()));
}

TEST(Manifest, WithoutUnshadowedPassItIsStillVersion1) {
  // Captures without the pass stay readable by builds that read version 1 only; a version-1
  // manifest (no unshadowed field anywhere) reads as a capture without the pass.
  json j = manifest_to_json(sample_manifest());
  EXPECT_EQ(j["version"], 1);
  for (const json& f : j["frames"]) EXPECT_FALSE(f.contains("unshadowed"));
  Manifest back = manifest_from_json(j, "old/manifest.json");
  EXPECT_EQ(back.version, 1);
  EXPECT_FALSE(back.has_unshadowed());
  EXPECT_FALSE(back.frames[3].unshadowed.has_value());
  EXPECT_NE(error_of_call([&] {
              frame_pass_file(back, 3, FramePass::unshadowed);
            }).find("the capture has no unshadowed pass"),
            std::string::npos);
}

TEST(Manifest, UnshadowedErrorsNameTheField) {
  json good = manifest_to_json(manifest_with_unshadowed());
  EXPECT_EQ(error_of(good), "(no error)");
  json j = good;
  j["frames"][3].erase("unshadowed");
  EXPECT_ERROR(j,
               "field \"frames[3].unshadowed\" is missing but frames[0] has one (the "
               "unshadowed pass covers every frame or none)");
  j = manifest_to_json(sample_manifest());
  j["frames"][2]["unshadowed"] = {{"file", "u.exr"}};
  EXPECT_ERROR(j, "field \"frames[2].unshadowed\" is present but frames[0] has none");
  j = good;
  j["frames"][6]["unshadowed"]["file"] = "frame_0002.exr";
  EXPECT_ERROR(j,
               "field \"frames[6].unshadowed.file\" names \"frame_0002.exr\", which frames[2] "
               "already uses");
  j = good;
  j["frames"][1]["unshadowed"]["file"] = j["frames"][1]["file"];
  EXPECT_ERROR(j, "field \"frames[1].unshadowed.file\" names \"frame_0001.exr\", which frames[1]");
  j = good;
  j["frames"][1]["unshadowed"]["file"] = "../u.exr";
  EXPECT_ERROR(j, "field \"frames[1].unshadowed.file\" must stay inside the capture folder");
  j = good;
  j["frames"][5]["unshadowed"].erase("skip_reason");
  EXPECT_ERROR(j, "field \"frames[5].unshadowed.skip_reason\" is missing");
  j = good;
  j["frames"][4]["unshadowed"] = "unshadowed_0004.exr";
  EXPECT_ERROR(j, "field \"frames[4].unshadowed\" must be a JSON object");
}

TEST(Manifest, WriteIsAtomicAndReadsBack) {
  fs::path dir = fs::temp_directory_path() / ("plenillum_manifest_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Manifest m = sample_manifest();
  write_manifest(m, dir);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  Manifest back = read_manifest(dir);  // the folder
  EXPECT_EQ(manifest_to_json(back), manifest_to_json(m));
  back = read_manifest(dir / "manifest.json");  // or the file itself
  EXPECT_EQ(back.frames.size(), 12u);

  std::ofstream(dir / "manifest.json") << "{ \"format\": ";
  try {
    read_manifest(dir);
    ADD_FAILURE() << "truncated JSON was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json: not valid JSON"), std::string::npos);
  }
  m.frames.pop_back();  // an inconsistent manifest is never written
  EXPECT_THROW(write_manifest(m, dir), Error);
  fs::remove_all(dir);
}

TEST(Manifest, MetaDropsFramesAndListsSkipped) {
  json meta = manifest_meta(sample_manifest());
  EXPECT_FALSE(meta.contains("frames"));
  ASSERT_EQ(meta["skipped"].size(), 1u);
  EXPECT_EQ(meta["skipped"][0]["index"], 5);
  EXPECT_EQ(meta["grid"]["n_phi"], 4);
}

}  // namespace
}  // namespace plenillum
