// semap: the command line of the Semap semantic mapper. Exit codes: 0 success, 1 bad input or
// options (message on stderr), 2 usage error, 3 internal error (a bug), 130 cancelled.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "core/error.h"

#ifndef SEMAP_VERSION
#define SEMAP_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{
      "Semap: semantic mapping of road scenes from calibrated stereo sequences.\n"
      "Run 'semap demo' to see every stage on a synthetic street.",
      "semap"};
  app.set_version_flag("--version", std::string("semap ") + SEMAP_VERSION);
  app.require_subcommand(1);
  semap::app::AddDemoCommand(app);
  semap::app::AddRunCommand(app);
  semap::app::AddWorkflowCommand(app);
  semap::app::AddInfoCommand(app);
  semap::app::AddSynthCommand(app);
  semap::app::AddEditSceneCommand(app);
  semap::app::AddDepthCommand(app);
  semap::app::AddEvalDepthCommand(app);
  semap::app::AddEvalLabelsCommand(app);
  semap::app::AddOdometryCommand(app);
  semap::app::AddEvalOdometryCommand(app);
  semap::app::AddFuseCommand(app);
  semap::app::AddOctreeCommand(app);
  semap::app::AddGroundmapCommand(app);
  semap::app::AddLabelMeshCommand(app);
  semap::app::AddExportGtCommand(app);
  semap::app::AddEditMeshCommand(app);
  semap::app::AddPropagateCommand(app);
  semap::app::AddSimplifyMeshCommand(app);
  semap::app::AddTrainCommand(app, argc, argv);
  semap::app::AddLabelCommand(app);
  semap::app::AddCrfCommand(app);
  semap::app::AddSetCrfCommand(app, argc, argv);
  semap::app::AddTrainRecursiveCommand(app);
  semap::app::AddRecursiveCommand(app);
#ifdef SEMAP_WITH_UI
  semap::app::AddViewCommands(app, argc, argv);
#endif
  // "semap nosuch --help" would print the general help and succeed: an unknown command is a
  // usage error whatever follows it.
  if (argc > 1 && argv[1][0] != '-' &&
      app.get_subcommands([&](const CLI::App* c) { return c->check_name(argv[1]); }).empty()) {
    std::fprintf(stderr, "semap: unknown command '%s'; 'semap --help' lists the commands\n",
                 argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, the version or the usage error
    return code == 0 ? 0 : 2;
  } catch (const semap::Cancelled&) {
    std::fprintf(stderr, "\nsemap: cancelled\n");
    return 130;
  } catch (const semap::Error& e) {
    std::fprintf(stderr, "\nsemap: error: %s\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // The system refused a file operation (a name too long, no permission, a full disk): the
    // user's problem to fix, named by its path, not an internal error.
    std::fprintf(stderr, "\nsemap: error: %s: %s\n", e.path1().c_str(), e.code().message().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nsemap: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
