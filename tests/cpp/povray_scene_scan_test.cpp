// The POV-Ray scene scan behind the dark-frame report: keywords with their lines, comments and
// strings skipped, #ifndef (PLENILLUM) guards (and #ifdef's #else) seen through nested blocks,
// includes next to the scene followed once, others not; and the static-layer codec's round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "container/static_layer_codec.h"
#include "sampler/povray_scene_scan.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

struct ScanScratch {
  fs::path dir = fs::temp_directory_path() / ("plenillum-scan-" + std::to_string(::getpid()));
  ScanScratch() { fs::create_directories(dir); }
  ~ScanScratch() { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

std::string describe(const std::vector<SceneFinding>& f) {
  std::string s;
  for (const SceneFinding& x : f)
    s += x.file.filename().string() + ":" + std::to_string(x.line) + ":" + x.keyword +
         (x.guarded ? ":guarded" : "") + " ";
  return s;
}

TEST(PovraySceneScan, FindsKeywordsGuardsAndIncludes) {
  ScanScratch s;
  s.write("lamp.inc", "// a lamp\nlight_source { <0, 5, 0> rgb 1 }\n#include \"scene.pov\"\n");
  fs::path scene = s.write("scene.pov",
                           "#include \"colors.inc\"  // POV-Ray's own: not next to the scene\n"
                           "#include \"lamp.inc\"\n"
                           "/* light_source in a comment\n   sky_sphere too */\n"
                           "#declare Name = \"emission in a string\";\n"
                           "#ifndef (PLENILLUM)\n"
                           "  #if (1) light_source { <1, 1, 1> rgb 1 } #end\n"
                           "#else\n"
                           "  sky_sphere { pigment { rgb 1 } }\n"
                           "#end\n"
                           "#ifdef (PLENILLUM) #else light_source { 0 rgb 1 } #end\n"
                           "sphere { 0, 1 finish { emission 1 ambient 0.1 } }\n"
                           "background { rgb 1 } fog_type\n");
  EXPECT_EQ(describe(scan_povray_scene(scene)),
            "lamp.inc:2:light_source scene.pov:7:light_source:guarded scene.pov:9:sky_sphere "
            "scene.pov:11:light_source:guarded scene.pov:12:emission scene.pov:12:ambient "
            "scene.pov:13:background ");
  EXPECT_TRUE(finding_adds_light("sky_sphere"));
  EXPECT_FALSE(finding_adds_light("background"));
  EXPECT_THROW(scan_povray_scene(s.dir / "missing.pov"), Error);
}

TEST(StaticLayerCodec, RoundTripsAndRefusesTheWrongSize) {
  std::vector<float> rgb = {0.f, 1.5f, -0.25f, 3e-8f, 65504.f, 0.125f};
  std::vector<uint8_t> bytes = encode_static_layer(rgb);
  EXPECT_EQ(decode_static_layer(bytes, 2, "t"), rgb);
  EXPECT_THROW(decode_static_layer(bytes, 3, "t"), Error);
}

}  // namespace
}  // namespace plenillum
