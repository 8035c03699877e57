// POV-Ray driver: frame ranges, run splitting, the generated include, cancellation (children
// killed, temporaries removed, no partial frame left) and its errors, with real POV-Ray.
#include "sampler/povray_driver.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "image/image_io.h"
#include "sampler/povray_pool.h"
#include "sampler/povray_sdl.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

fs::path bundled_scene(const std::string& name) {
  return fs::path(PLENILLUM_SOURCE_DIR) / "povray_templates/scenes" / name;
}

PovrayCaptureOptions cube_capture(const fs::path& out) {
  PovrayCaptureOptions o;
  o.povray.scene = bundled_scene("cube.pov");
  o.povray.camera.eye = {2.5, 1.5, -2};
  o.povray.camera.look_at = {0, 0, 0};
  o.povray.width = 32;
  o.povray.height = 16;
  o.grid = {2, 4, GridLayout::gauss_legendre};
  o.output_dir = out;
  return o;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PovrayDriver, ParsesFrameRanges) {
  FrameRange r = parse_frame_range("3-7", "--frames");
  EXPECT_EQ(r.first, 3);
  EXPECT_EQ(r.last, 7);
  r = parse_frame_range("5", "--frames");
  EXPECT_EQ(r.first, 5);
  EXPECT_EQ(r.last, 5);
  EXPECT_NE(error_of([] { parse_frame_range("7-3", "--frames"); }).find("--frames"),
            std::string::npos);
  EXPECT_THROW(parse_frame_range("a-b", "--frames"), Error);
  EXPECT_THROW(parse_frame_range("-3", "--frames"), Error);
}

TEST(PovrayDriver, SplitsIndicesIntoConsecutiveRuns) {
  auto runs = split_into_runs({0, 1, 2, 5, 6, 9}, 2, 8, 4);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].first, 0);
  EXPECT_EQ(runs[0].last, 1);
  EXPECT_EQ(runs[1].first, 2);
  EXPECT_EQ(runs[1].last, 2);
  EXPECT_EQ(runs[2].first, 5);
  EXPECT_EQ(runs[2].last, 6);
  EXPECT_EQ(runs[3].first, 9);
  EXPECT_EQ(runs[3].last, 9);
}

TEST(PovrayDriver, GridIncludeHoldsEveryGridDirection) {
  SphereGrid grid({3, 5, GridLayout::fejer});
  std::string inc = povray_grid_include(CameraModel{}, 32, 16, grid, 1e5);
  std::regex vec(R"(^  <([^,]+), ([^,]+), ([^>]+)>,?  // (\d+):)");
  int seen = 0;
  std::istringstream lines(inc);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, vec)) continue;
    Vec3 d = grid.direction(std::stoi(m[4]));  // POV-Ray coordinates are the core's
    EXPECT_DOUBLE_EQ(std::stod(m[1]), d.x);
    EXPECT_DOUBLE_EQ(std::stod(m[2]), d.y);
    EXPECT_DOUBLE_EQ(std::stod(m[3]), d.z);
    ++seen;
  }
  EXPECT_EQ(seen, grid.size());
}

TEST(PovrayDriver, GroupsIncludeListsEachGroupsMembers) {
  std::string inc = povray_groups_include("/tmp/g.inc", {{4, 5, 6}, {9}, {0, 2}}, true);
  EXPECT_NE(inc.find("#include \"/tmp/g.inc\""), std::string::npos);
  EXPECT_NE(inc.find("#declare PL_Mode = \"groups\";"), std::string::npos);
  EXPECT_NE(inc.find("PL_Group_Shadowless = true;"), std::string::npos);
  EXPECT_NE(inc.find("PL_Group_Count = 3;"), std::string::npos);
  EXPECT_NE(inc.find("PL_Group_First = array[3] {0, 3, 4}"), std::string::npos);
  EXPECT_NE(inc.find("PL_Group_Size = array[3] {3, 1, 2}"), std::string::npos);
  EXPECT_NE(inc.find("PL_Group_Members = array[6] {4, 5, 6, 9, 0, 2}"), std::string::npos);
}

TEST(PovrayDriver, CancelKillsPovrayAndLeavesOnlyWholeFrames) {
  TempFolder tmp("cancel");
  PovrayCaptureOptions o = cube_capture(tmp.path / "cap");
  o.povray.scene = bundled_scene("attic.pov");
  o.povray.width = 256;
  o.povray.height = 128;
  o.grid = {2, 6, GridLayout::gauss_legendre};
  int calls = 0;
  o.progress = [&](long done, long, const std::string&) { return ++calls < 12 && done < 3; };
  EXPECT_THROW(capture_povray(o), Cancelled);
  int frames = 0;
  for (const auto& e : fs::directory_iterator(o.output_dir)) {
    std::string name = e.path().filename().string();
    EXPECT_EQ(name.rfind(".plenillum-tmp", 0), std::string::npos) << name << " left behind";
    if (name.rfind("frame_", 0) == 0) {
      EXPECT_EQ(read_image(e.path()).width, 256) << name;  // whole and readable
      ++frames;
    }
  }
  EXPECT_LT(frames, 12);
  // Resuming finishes the capture without rendering the whole frames again.
  o.progress = nullptr;
  PovrayCaptureReport r = capture_povray(o);
  EXPECT_EQ(r.already_present, frames);
  EXPECT_EQ(int(r.rendered.size()), 12 - frames);
}

TEST(PovrayDriver, ErrorsNameTheCause) {
  TempFolder tmp("errors");
  PovrayCaptureOptions o = cube_capture(tmp.path / "cap");
  o.povray.scene = tmp.path / "missing.pov";
  EXPECT_NE(error_of([&] { capture_povray(o); }).find("missing.pov: scene file not found"),
            std::string::npos);

  o = cube_capture(tmp.path / "cap");
  o.povray.povray = "plenillum-no-such-povray";
  EXPECT_NE(error_of([&] { capture_povray(o); }).find("POV-Ray not found on PATH"),
            std::string::npos);

  o = cube_capture(tmp.path / "cap");
  o.frames = FrameRange{6, 8};
  EXPECT_NE(error_of([&] { capture_povray(o); }).find("frames"), std::string::npos);

  fs::path broken = tmp.path / "broken.pov";
  std::ofstream(broken) << "sphere { 0, 1 pigment { rgb 1 } }\nundeclared_thing\n";
  o = cube_capture(tmp.path / "cap");
  o.povray.scene = broken;
  std::string msg = error_of([&] { capture_povray(o); });
  EXPECT_NE(msg.find("broken.pov"), std::string::npos) << msg;
  EXPECT_NE(msg.find("undeclared_thing"), std::string::npos) << msg;  // POV-Ray's own message
}

// Positional lights become their POV-Ray light_source (tests/python/test_lights_povray.py
// renders them against plenillum's relighting).
TEST(PovrayDriver, PositionalLightsBecomePovrayLightSources) {
  Light spot;
  spot.type = LightType::spot;
  spot.position = {0, 2, 0};
  spot.axis = {0, -1, 0};
  spot.cone_angle_deg = 40;
  spot.blend = 0.25;
  spot.falloff = Falloff::none;
  std::string sdl = povray_positional_light(spot);
  EXPECT_NE(sdl.find("spotlight point_at <0, 1, 0>"), std::string::npos) << sdl;
  EXPECT_NE(sdl.find("radius 30 falloff 40"), std::string::npos) << sdl;
  EXPECT_EQ(sdl.find("fade_power"), std::string::npos) << sdl;
  Light point;
  point.type = LightType::point;  // inverse_square: 5e5 x colour, fade_distance 1e-3
  EXPECT_NE(povray_positional_light(point).find("fade_distance 0.001 fade_power 2"),
            std::string::npos);
  Light projector;
  projector.type = LightType::projector;
  EXPECT_NE(error_of([&] { povray_positional_light(projector); }).find("slide"),
            std::string::npos);
  Light env;
  env.type = LightType::environment;
  EXPECT_NE(error_of([&] { povray_lights_include({}, 8, 4, {env}, 1e5); }).find("light 0"),
            std::string::npos);
}

}  // namespace
}  // namespace plenillum
