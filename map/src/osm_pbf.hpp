#pragma once
// The road reader's PBF decoder (internal to dgkit::map): what libosmium's reader gives the road
// handler, value for value and in the same order, but with the file mapped, blobs inflated by
// libdeflate on every core and only the fields the road graph reads decoded (node ids and
// locations, ways' ids, highway tags and node ids, relation members). bench_raster figure 5.
#include <string>

namespace dgkit::map::detail {

class RoadHandler;

// Reads the PBF file into h (bounds, then every object in file order). Blobs are raw, zlib or
// lz4 (lzma and zstd blobs are errors, as in libosmium). Returns false, before giving h anything, for a file
// without a blob, which libosmium's reader then reads.
// Throws osmium::pbf_error (libosmium's messages, with the blob and its byte offset) for a
// broken file, DataError when it cannot be opened.
bool read_pbf_roads(const std::string& file, RoadHandler& h);

}  // namespace dgkit::map::detail
