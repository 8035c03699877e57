// scan_povray_scene and the words the dark-frame report uses for each finding (see
// povray_scene_scan.h).
#include "sampler/povray_scene_scan.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

const std::set<std::string> kKeywords = {"light_source", "sky_sphere", "background", "emission",
                                         "ambient",      "media",      "fog",        "radiosity",
                                         "photons",      "aperture"};
const std::set<std::string> kOpeners = {"if", "ifdef", "ifndef", "while", "for", "macro", "switch"};

// One open directive block: does it guard against PLENILLUM, and in which branch?
struct Block {
  bool guards_main = false;  // #ifndef (PLENILLUM): its first branch is left out of captures
  bool guards_else = false;  // #ifdef (PLENILLUM): its #else branch is
  bool in_else = false;
  bool guarded() const { return in_else ? guards_else : guards_main; }
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot read the scene");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Scanner {
 public:
  std::vector<SceneFinding> findings;

  void scan(const fs::path& file, int depth) {
    const fs::path canonical = fs::weakly_canonical(file);
    if (depth > 16 || !visited_.insert(canonical).second) return;
    const std::string text = read_text(file);
    int line = 1;
    for (size_t i = 0; i < text.size();) {
      const char c = text[i];
      if (c == '\n') {
        ++line, ++i;
      } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
        while (i < text.size() && text[i] != '\n') ++i;
      } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
        i += 2;
        while (i + 1 < text.size() && !(text[i] == '*' && text[i + 1] == '/'))
          line += text[i++] == '\n';
        i += 2;
      } else if (c == '"') {
        ++i;
        while (i < text.size() && text[i] != '"' && text[i] != '\n') i += text[i] == '\\' ? 2 : 1;
        ++i;
      } else if (c == '#') {
        i = directive(text, i + 1, file, line, depth);
      } else if (word_char(c)) {
        size_t j = i;
        while (j < text.size() && word_char(text[j])) ++j;
        const std::string word = text.substr(i, j - i);
        if (kKeywords.count(word) && !std::isdigit(static_cast<unsigned char>(c)))
          findings.push_back({word, file, line, guarded()});
        i = j;
      } else {
        ++i;
      }
    }
  }

 private:
  std::set<fs::path> visited_;
  std::vector<Block> blocks_;

  bool guarded() const {
    return std::any_of(blocks_.begin(), blocks_.end(), [](const Block& b) { return b.guarded(); });
  }

  // A directive after '#': returns where scanning goes on (the rest of its line is looked at
  // for an #include's name or an #ifndef's condition only).
  size_t directive(const std::string& text, size_t i, const fs::path& file, int line, int depth) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    size_t j = i;
    while (j < text.size() && word_char(text[j])) ++j;
    const std::string word = text.substr(i, j - i);
    const size_t eol = std::min(text.find('\n', j), text.size());
    const std::string rest = text.substr(j, eol - j);
    const bool names_us = rest.find("PLENILLUM") != std::string::npos;
    if (kOpeners.count(word)) {
      Block b;
      b.guards_main = word == "ifndef" && names_us;
      b.guards_else = word == "ifdef" && names_us;
      blocks_.push_back(b);
    } else if ((word == "else" || word == "elseif") && !blocks_.empty()) {
      blocks_.back().in_else = true;
    } else if (word == "end" && !blocks_.empty()) {
      blocks_.pop_back();
    } else if (word == "include") {
      const size_t q0 = rest.find('"'), q1 = q0 == std::string::npos ? q0 : rest.find('"', q0 + 1);
      if (q1 != std::string::npos) {
        const fs::path next = file.parent_path() / rest.substr(q0 + 1, q1 - q0 - 1);
        std::error_code ec;
        if (fs::is_regular_file(next, ec)) scan(next, depth + 1);
      }
      return eol;
    }
    (void)line;
    return j;
  }
};

}  // namespace

std::vector<SceneFinding> scan_povray_scene(const fs::path& scene) {
  Scanner s;
  s.scan(scene, 0);
  return s.findings;
}

bool finding_adds_light(const std::string& k) {
  return k != "background" && k != "ambient" && k != "aperture";
}

std::string finding_effect(const std::string& k) {
  if (k == "light_source") return "the scene's own light: it lights every frame";
  if (k == "sky_sphere") return "a sky: it shows in every frame";
  if (k == "emission") return "a glowing surface: it shows in every frame";
  if (k == "media") return "media: what it emits shows in every frame (the grid light it scatters is relit)";
  if (k == "fog") return "fog: its colour shows in every frame";
  if (k == "radiosity") return "radiosity: the scene's own light bounces in every frame; its sampling makes frames differ slightly";
  if (k == "photons") return "photons: caustics of the scene's own lights show in every frame";
  if (k == "background") return "no effect: plenillum.inc's black background comes later and wins";
  if (k == "ambient") return "no effect: plenillum.inc sets ambient_light 0";
  if (k == "aperture") return "focal blur: no effect, the capture's own camera replaces the scene's";
  return k;
}

}  // namespace plenillum
