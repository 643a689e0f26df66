// A small text file (an XDMF index) written whole or not at all: to NAME.part, flushed and
// checked, then renamed over NAME, so that a failed write (a full disk) leaves the previous
// file readable. Used by both programs' outputs (bubbly-flow's fields.xmf, the plugin's
// bubbles.xmf); standard library only.
#pragma once

#include <string>

namespace bubbly::coupler {

// throws std::runtime_error naming the file and the cause ("No space left on device")
void write_text_file(const std::string &path, const std::string &text);

}  // namespace bubbly::coupler
