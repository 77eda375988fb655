// mcnr: a thin front end; each subcommand lives in its own file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <utility>

#include "renderer/scene_json.h"
#include "tools/bench_command.h"
#include "tools/cli_help.h"
#include "tools/compare_command.h"
#include "tools/denoise_command.h"
#include "tools/gather_command.h"
#include "tools/memory.h"
#include "tools/reference_command.h"
#include "tools/render_command.h"
#include "tools/render_options.h"
#include "tools/run_command.h"
#include "tools/version.h"

namespace {

std::vector<std::string> subcommandNames(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    return names;
}

// "unknown subcommand renderr; did you mean render?"
std::string unknownSubcommand(const CLI::App& app, const std::string& typed) {
    const std::vector<std::string> names = subcommandNames(app);
    const std::string best = mcnr::closestName(typed, names);
    if (!best.empty()) return "unknown subcommand " + typed + "; did you mean " + best + "?";
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return "unknown subcommand " + typed + "; expected one of: " + list;
}

// `mcnr help [SUBCOMMAND]`.
void addHelpCommand(CLI::App& app) {
    auto topic = std::make_shared<std::string>();
    CLI::App* sub = app.add_subcommand("help", "Show the help of mcnr or of one subcommand");
    sub->add_option("subcommand", *topic, "The subcommand to explain")->type_name("SUBCOMMAND");
    sub->footer("Example:\n  mcnr help run");
    sub->callback([&app, topic] {
        if (topic->empty()) {
            // Not app.help(): that shows the help of the subcommand being run, this one.
            std::cout << app.get_formatter()->make_help(&app, app.get_name(),
                                                        CLI::AppFormatMode::Normal);
            return;
        }
        const auto subs = std::as_const(app).get_subcommands(
            [&](const CLI::App* s) { return s->get_name() == *topic; });
        if (subs.empty()) throw mcnr::InputError(unknownSubcommand(app, *topic));
        std::cout << subs.front()->help(app.get_name());
    });
}

}  // namespace

int main(int argc, char** argv) {
    mcnr::keepFreedMemory();
    CLI::App app{std::string("mcnr ") + mcnr::kVersion +
                     ": motion-compensated noise reduction for ray-traced animation",
                 "mcnr"};
    app.formatter(std::make_shared<mcnr::HelpFormatter>());  // subcommands inherit it
    app.set_version_flag("--version", std::string("mcnr ") + mcnr::kVersion,
                         "Print the version and exit");
    app.set_help_flag("-h,--help", "Print this help and exit");
    app.require_subcommand(0, 1);
    app.footer(
        "Run `mcnr help SUBCOMMAND` for a subcommand's options.\n"
        "Example:\n  mcnr run\n  renders, denoises, supersamples and measures "
        "scenes/paper-wood.json into mcnr-run/ (open mcnr-run/report.html)");
    int exitCode = 0;
    mcnr::addRunCommand(app, exitCode);
    mcnr::addRenderCommand(app, exitCode);
    mcnr::addDenoiseCommand(app, exitCode);
    mcnr::addReferenceCommand(app, exitCode);
    mcnr::addCompareCommand(app, exitCode);
    mcnr::addGatherCommand(app, exitCode);
    mcnr::addBenchCommand(app, exitCode);
    addHelpCommand(app);
    try {
        // A first word that is no subcommand is a typo more often than not.
        if (argc > 1 && argv[1][0] != '-') {
            const std::vector<std::string> names = subcommandNames(app);
            if (std::find(names.begin(), names.end(), argv[1]) == names.end())
                throw mcnr::InputError(unknownSubcommand(app, argv[1]));
        }
        app.parse(argc, argv);
        if (app.get_subcommands().empty()) std::cout << app.help();
    } catch (const CLI::Success& e) {  // --help, --version
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "mcnr: %s\n", e.what());
        return 2;
    } catch (const mcnr::SceneError& e) {
        std::fprintf(stderr, "mcnr: %s\n", e.what());
        return 2;
    } catch (const mcnr::InputError& e) {
        std::fprintf(stderr, "mcnr: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mcnr: error: %s\n", e.what());
        return 1;
    }
    return exitCode;
}
