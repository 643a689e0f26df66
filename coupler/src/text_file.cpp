// Whole-or-nothing text files (text_file.h).
#include "bubbly/coupler/text_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace bubbly::coupler {

void write_text_file(const std::string &path, const std::string &text) {
  const std::string tmp = path + ".part";
  {
    errno = 0;
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot create " + tmp + ": " + std::strerror(errno));
    // a full disk shows at the write, the flush or the close: keep the first cause
    errno = 0;
    out << text;
    int cause = out ? 0 : errno;
    out.flush();
    if (!cause && !out) cause = errno;
    out.close();
    if (!cause && !out) cause = errno;
    if (!out)
      throw std::runtime_error("writing " + tmp + " failed: " +
                               (cause ? std::strerror(cause) : "stream error") + "; " + path +
                               " keeps its previous content");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace bubbly::coupler
