// How the mcnr executable talks about itself: its help layout (value names and defaults, no
// parser internals) and the "did you mean" of a mistyped subcommand.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace mcnr {

// Prints an option as "--spp N" with its description, "(required)" where it is; the defaults
// are in the descriptions.
class HelpFormatter : public CLI::Formatter {
  public:
    std::string make_option_opts(const CLI::Option* opt) const override;
    std::string make_option_desc(const CLI::Option* opt) const override;
};

// The closest of `names` to `typed` within a few edits, or empty.
std::string closestName(const std::string& typed, const std::vector<std::string>& names);

}  // namespace mcnr
