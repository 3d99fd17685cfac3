#include "token_file.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

namespace uamp::cli {

bool ReadTokenFile(const std::string& path, std::string* token, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = std::string("cannot read it: ") + std::strerror(errno);
    return false;
  }
  std::ostringstream content;
  content << in.rdbuf();
  std::string text = content.str();
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text.empty()) {
    *error = "it is empty";
    return false;
  }
  if (text.find('\n') != std::string::npos) {
    *error = "the token must be one line";
    return false;
  }
  struct stat status {};
  if (::stat(path.c_str(), &status) == 0 && (status.st_mode & (S_IRGRP | S_IROTH)) != 0) {
    std::cerr << "uamp: warning: " << path << " may be read by other users (chmod 600 it)\n";
  }
  *token = std::move(text);
  return true;
}

}  // namespace uamp::cli
