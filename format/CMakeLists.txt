# format/: the .mcs container (chunks, varints, CRC32C) and the byte-level coders its payloads
# use (zstd helpers, the adaptive binary range coder). Depends on zstd and the standard
# library only.
add_library(mc_format
  crc32c.cpp
  file_io.cpp
  # container: begin
  bytes.cpp
  byte_io.cpp
  compression.cpp
  range_coder.cpp
  container_writer.cpp
  container_reader.cpp
  # container: end
)
target_link_libraries(mc_format PUBLIC mc_base PRIVATE mc_warnings zstd::libzstd_shared)
target_include_directories(mc_format PUBLIC ${PROJECT_SOURCE_DIR})
