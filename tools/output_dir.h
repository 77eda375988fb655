// An output folder that one mcnr process writes at a time: a lock held for the process's life,
// and temporary file names that are unique to the writer, so a killed run's leftovers are
// recognised and removed by the next one.
#pragma once

#include <string>

namespace mcnr {

// flock on DIR/.mcnr.lock, taken without waiting and held until the object goes (or the
// process ends, however it ends). Creates DIR. Throws InputError naming the folder and the
// holder's pid when another process holds it. Once held, removes the temporaries in DIR and its
// subfolders whose writer is gone.
class OutputLock {
  public:
    explicit OutputLock(const std::string& dir);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

  private:
    int fd_ = -1;
};

// DIR/.NAME.<pid>-<random>.tmp<ext> beside DIR/NAME<ext>: unique to this writer, hidden, and
// with the extension last (OpenImageIO picks the format from it).
std::string temporaryPathFor(const std::string& path);

// The writer's pid in a name made by temporaryPathFor; 0 when `name` is not one.
int temporaryWriterPid(const std::string& name);

// Removes the temporaries in `dir` and its direct subfolders whose writer is no longer running
// (and the fixed-name *.tmp.* files of older versions). Returns how many it removed.
int removeStaleTemporaries(const std::string& dir);

}  // namespace mcnr
