#include "cli_help.h"

#include <algorithm>
#include <numeric>

namespace mcnr {

std::string HelpFormatter::make_option_opts(const CLI::Option* opt) const {
    if (opt->get_positional() || opt->get_type_size() == 0) return {};
    // The value's name without what validators append ("INT:INT in [0 - 10]").
    std::string name = opt->get_type_name();
    name = name.substr(0, name.find(':'));
    if (name.empty()) return {};
    return " " + name + (opt->get_expected_max() > 1 ? " ..." : "");
}

std::string HelpFormatter::make_option_desc(const CLI::Option* opt) const {
    return opt->get_description() + (opt->get_required() ? " (required)" : "");
}

namespace {
size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), 0);
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = up;
        }
    }
    return row[b.size()];
}
}  // namespace

std::string closestName(const std::string& typed, const std::vector<std::string>& names) {
    std::string best;
    size_t bestDistance = std::max<size_t>(2, typed.size() / 3) + 1;
    for (const std::string& n : names) {
        const size_t d = editDistance(typed, n);
        if (d < bestDistance) {
            bestDistance = d;
            best = n;
        }
    }
    return best;
}

}  // namespace mcnr
