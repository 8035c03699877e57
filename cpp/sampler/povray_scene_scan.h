// What a POV-Ray scene's text says about light that does not come from the grid: its own
// light_source statements, sky_sphere, background, emission, ambient, media, fog, radiosity,
// photons and camera focal blur, each with its file and line and whether it sits inside a
// `#ifndef (PLENILLUM)` guard (the driver's wrapper declares PLENILLUM, so a guarded light is left
// out of every capture frame). Includes are followed when the file is next to the including one
// (the scene's own files, not POV-Ray's standard includes). A lexical scan, not a parser: it
// skips comments and strings and tracks #if/#ifdef/#ifndef/#while/#for/#macro/#switch … #end.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace plenillum {

struct SceneFinding {
  std::string keyword;          // light_source, sky_sphere, background, emission, ...
  std::filesystem::path file;   // as found (the scene, or an include next to it)
  int line = 0;                 // 1-based
  bool guarded = false;         // inside #ifndef (PLENILLUM) … #end (or #ifdef's #else)
};

// Every finding in `scene` and the includes next to it, in reading order. Throws Error when the
// scene cannot be read.
std::vector<SceneFinding> scan_povray_scene(const std::filesystem::path& scene);

// What a keyword does to a capture, in a few words ("lights every frame: static layer", …).
std::string finding_effect(const std::string& keyword);
// Whether the keyword puts light into the frames that the grid light does not (false for
// background and ambient, which the templates neutralise, and for focal blur).
bool finding_adds_light(const std::string& keyword);

}  // namespace plenillum
