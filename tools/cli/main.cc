// mechsearch: a MuJoCo simulator for mechanical search (finding a target in a heap).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <mujoco/mujoco.h>

#include "commands.h"
#include "mechsearch/base/version.h"

namespace {
// MuJoCo's own warnings and errors reach the user on stderr
void MujocoWarning(const char* msg) { std::fprintf(stderr, "MuJoCo warning: %s\n", msg); }
// a MuJoCo error cannot be recovered from: say it and exit (its default waits for Enter);
// run folders resume from the last finished trial
[[noreturn]] void MujocoError(const char* msg) {
  std::fprintf(stderr, "mechsearch: MuJoCo error: %s\n", msg);
  std::fflush(stderr);
  std::_Exit(1);
}
}  // namespace

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  mju_user_error = MujocoError;
  // the library loaded is the one compiled against (an older libmujoco on the path would
  // step other physics under the pinned version's name)
  if (mj_version() != mjVERSION_HEADER) {
    std::fprintf(stderr, "mechsearch: libmujoco %s loaded, but built against MuJoCo %d\n",
                 mj_versionString(), mjVERSION_HEADER);
    return 1;
  }
  CLI::App app{"mechsearch: simulate robotic mechanical search (MuJoCo + EGL + OpenCV)"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Every command's options");
  app.set_version_flag("--version", std::string("mechsearch ") + mechsearch::ProjectVersion() +
                                        " (commit " + mechsearch::GitCommit() + ", MuJoCo " +
                                        mj_versionString() + ")");
  // the commands, grouped as the data flows: configuration, objects, heaps, the study and
  // its evaluations, datasets, measurements
  mechsearch::cli::RegisterConfigCommand(app);
  mechsearch::cli::RegisterObjectsCommand(app);
  mechsearch::cli::RegisterHeapCommand(app);
  mechsearch::cli::RegisterHeapStatsCommand(app);
  mechsearch::cli::RegisterStudyCommands(app);
  // the main job at the top: the seed's study in its simulator
  mechsearch::cli::RegisterReproduceCommand(app, "reproduce");
  mechsearch::cli::RegisterRolloutCommand(app);
  mechsearch::cli::RegisterEvalCommands(app);
  mechsearch::cli::RegisterDatasetCommand(app);
  mechsearch::cli::RegisterSlurmCommands(app);
  mechsearch::cli::RegisterProfileCommand(app);
  mechsearch::cli::RegisterScalingCommand(app);
  mechsearch::cli::RegisterPhysicsSweepCommand(app);
#ifdef MECHSEARCH_HAVE_BULLET
  mechsearch::cli::RegisterPeerCommand(app);
#endif
  mechsearch::cli::RegisterRenamedCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Error& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mechsearch: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
