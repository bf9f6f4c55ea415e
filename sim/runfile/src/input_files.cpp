// The record of the files a scene read besides its text (Header::input_files).
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::runfile {

namespace {

/// The first word of each line: the digests of a record, in order.
std::vector<std::string_view> digests(std::string_view record) {
  std::vector<std::string_view> out;
  while (!record.empty()) {
    const std::size_t end = std::min(record.find('\n'), record.size());
    const std::string_view line = record.substr(0, end);
    if (!line.empty()) out.push_back(line.substr(0, line.find(' ')));
    record.remove_prefix(std::min(end + 1, record.size()));
  }
  return out;
}

}  // namespace

std::string input_file_lines(const std::vector<std::string>& paths) {
  std::string lines;
  for (const std::string& path : paths) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      throw InputError(fmt::format("{}: cannot read a file the scene reads: {}", path, std::strerror(errno)));
    }
    std::ostringstream bytes;
    bytes << in.rdbuf();
    lines += fmt::format("{}  {}\n", sha256_hex(bytes.str()), path);
  }
  return lines;
}

bool same_input_contents(std::string_view a, std::string_view b) {
  return digests(a) == digests(b);
}

}  // namespace debrislab::runfile
