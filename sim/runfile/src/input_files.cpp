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

std::vector<InputFile> parse_input_file_lines(std::string_view record) {
  std::vector<InputFile> files;
  while (!record.empty()) {
    const std::size_t end = std::min(record.find('\n'), record.size());
    const std::string_view line = record.substr(0, end);
    if (const std::size_t split = line.find("  "); split != std::string_view::npos) {
      files.push_back({std::string(line.substr(0, split)), std::string(line.substr(split + 2))});
    }
    record.remove_prefix(std::min(end + 1, record.size()));
  }
  return files;
}

bool same_input_contents(std::string_view a, std::string_view b) {
  const std::vector<InputFile> first = parse_input_file_lines(a), second = parse_input_file_lines(b);
  if (first.size() != second.size()) return false;
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (first[k].sha256 != second[k].sha256) return false;
  }
  return true;
}

}  // namespace debrislab::runfile
