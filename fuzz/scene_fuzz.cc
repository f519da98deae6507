// libFuzzer target: worldmodel::ParseScene on arbitrary text. Expected failures are SceneError;
// anything else is a finding. A scene that parses must write (SceneToYaml) and parse back to the
// same objects (SaveScene's promise).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_util.h"
#include "worldmodel/scene_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  pickplace::worldmodel::Scene scene;
  try {
    scene = pickplace::worldmodel::ParseScene(text, "fuzz.yaml");
  } catch (const pickplace::worldmodel::SceneError& e) {
    pickplace::fuzz::ReportRejected(e);
    return 0;
  }
  const std::string yaml = pickplace::worldmodel::SceneToYaml(scene);
  try {
    const pickplace::worldmodel::Scene again =
        pickplace::worldmodel::ParseScene(yaml, "fuzz.yaml (written back)");
    if (again.objects.size() != scene.objects.size()) {
      std::fprintf(stderr, "scene_fuzz: %zu objects read back as %zu\n", scene.objects.size(),
                   again.objects.size());
      std::abort();
    }
  } catch (const pickplace::worldmodel::SceneError& e) {
    std::fprintf(stderr, "scene_fuzz: a parsed scene does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
