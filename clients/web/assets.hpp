// The page's files, embedded into the executable at build time (embed_assets.cmake).
#pragma once

#include <cstddef>
#include <string_view>

namespace compass::web {

struct Asset {
  const char* name;  // file name in clients/web/assets, e.g. "app.js"
  const char* data;
  std::size_t size;
  std::string_view view() const { return {data, size}; }
};

// nullptr when there is no such file.
const Asset* find_asset(std::string_view name);

}  // namespace compass::web
