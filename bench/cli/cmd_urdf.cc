// `ortamp urdf`: writes the robot's URDF from the scene configuration (scenes/panda_husky.urdf is
// this output for the default scene; a test keeps the two equal).
#include <cstdio>
#include <memory>

#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/json_io.h"
#include "sim/model/robot_urdf.h"

namespace ortamp::cli {

Runner addUrdfCommand(CLI::App& app) {
  struct Opts {
    SceneOption scene;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  o->scene.addOption(app);
  app.add_option("--out", o->out, "URDF file to write")->required();
  return [o] {
    const SceneConfig scene = o->scene.load();
    const std::string urdf = writeRobotUrdf(scene);
    // Parse it back before writing, so a configuration the chain cannot take never reaches a file.
    parseRobotUrdf(urdf, o->out);
    writeFileAtomically(o->out, urdf);
    std::fprintf(stderr, "wrote %s (scene '%s')\n", o->out.c_str(), scene.name.c_str());
    return 0;
  };
}

}  // namespace ortamp::cli
