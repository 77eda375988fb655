#include "output_folder.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "tools/render_options.h"

namespace mcnr {

void createOutputFolder(const std::string& path) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw InputError(path + ": cannot create the output folder: " + ec.message());
    if (!std::filesystem::is_directory(path, ec))
        throw InputError(path + ": expected an output folder, found a file");
    if (access(path.c_str(), W_OK | X_OK) != 0)
        throw InputError(path + ": cannot write into the output folder: " + std::strerror(errno));
}

}  // namespace mcnr
