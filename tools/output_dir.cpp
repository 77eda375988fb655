#include "output_dir.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <random>
#include <regex>

#include "tools/render_options.h"

namespace mcnr {
namespace fs = std::filesystem;

namespace {
// .NAME.<pid>-<16 hex digits>.tmp<ext>
const std::regex kTemporary(R"(^\..+\.(\d+)-[0-9a-f]{16}\.tmp(\.[^.]*)?$)");
// What versions before the lock wrote: NAME.tmp.EXT, a fixed name.
const std::regex kOldTemporary(R"(^[^.].*\.tmp\.[a-z0-9]+$)");

bool processRunning(int pid) {
    return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

std::string readHolder(int fd) {
    char text[32] = {};
    const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
    if (n <= 0) return "another process";
    std::string pid(text, size_t(n));
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    return "pid " + pid;
}
}  // namespace

OutputLock::OutputLock(const std::string& dir) {
    fs::create_directories(dir);
    const std::string path = (fs::path(dir) / ".mcnr.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path + ": cannot open the output folder's lock");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const std::string holder = readHolder(fd_);
        ::close(fd_);
        fd_ = -1;
        throw InputError(dir + ": another mcnr (" + holder +
                         ") is writing into this folder; expected a folder no other run uses");
    }
    // Who holds it, for the message a second run prints.
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
        // Only the message would lack the pid; the lock itself is held.
    }
    removeStaleTemporaries(dir);
}

OutputLock::~OutputLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the flock
}

std::string temporaryPathFor(const std::string& path) {
    static thread_local std::mt19937_64 random{std::random_device{}()};
    const fs::path p(path);
    char tag[48];
    std::snprintf(tag, sizeof tag, ".%d-%016llx.tmp", int(::getpid()),
                  (unsigned long long)random());
    return (p.parent_path() / ("." + p.stem().string() + tag + p.extension().string())).string();
}

int temporaryWriterPid(const std::string& name) {
    std::smatch m;
    if (!std::regex_match(name, m, kTemporary)) return 0;
    try {
        return std::stoi(m[1]);
    } catch (const std::exception&) {
        return 0;
    }
}

int removeStaleTemporaries(const std::string& dir) {
    int removed = 0;
    auto sweep = [&](const fs::path& folder) {
        std::error_code ec;
        for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
            if (!e.is_regular_file(ec)) continue;
            const std::string name = e.path().filename().string();
            const int pid = temporaryWriterPid(name);
            const bool stale = pid ? !processRunning(pid) : std::regex_match(name, kOldTemporary);
            if (stale && fs::remove(e.path(), ec)) ++removed;
        }
    };
    std::error_code ec;
    sweep(dir);
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
        if (e.is_directory(ec)) sweep(e.path());
    return removed;
}

}  // namespace mcnr
