#pragma once
// The standard 3DGS .ply layout (3DGS `save_ply`; OpenSplat and Photo-SLAM write the same),
// which every Gaussian-splat viewer reads:
//
//   ply
//   format binary_little_endian 1.0
//   element vertex N
//   property float x, y, z, nx, ny, nz          (normals always 0)
//   property float f_dc_0 .. f_dc_2             (SH DC coefficients, not RGB)
//   property float f_rest_0 .. f_rest_{3K−1}    (channel-major: K of R, then G, then B)
//   property float opacity                      (the logit)
//   property float scale_0 .. scale_2           (log-scale)
//   property float rot_0 .. rot_3               (raw quaternion w, x, y, z)
//   end_header
//
// then one record of float32 per Gaussian. K = (d+1)²−1 is 0, 3, 8 or 15 at SH degree d.
// Size on disk: 4·(17 + F)·N bytes of records (F = 3K f_rest floats), i.e. 68 B per
// Gaussian at degree 0 and 248 B at degree 3, plus the header: 410 + digits(N) bytes at
// degree 0, 1525 + digits(N) at degree 3 (SplatPlyFileSize computes it exactly).

#include <cstdint>
#include <filesystem>
#include <string>

#include "mgso/splat/gaussians.h"

namespace mgso::splat {

// Writes the map atomically (temporary file and rename). At SH degree d the file has its
// 3K f_rest properties; write_f_rest_zeros writes the degree-3 layout (45 f_rest) for any
// d < 3, the missing bands zero, for viewers that insist on f_rest (a degree-0 map then
// costs 248 B per Gaussian instead of 68). Throws InputError if the file cannot be written.
void WriteSplatPly(const std::filesystem::path& path, const Gaussians& gaussians,
                   bool write_f_rest_zeros = false);

// Reads a map in that layout as other tools write it: properties in any order, extra
// properties and comments ignored, f_rest count 0/9/24/45 giving SH degree 0..3, ascii or
// binary_little_endian, any numeric scalar property type (float and double included).
// Throws InputError naming the file and the problem for malformed or unsupported input.
Gaussians ReadSplatPly(const std::filesystem::path& path);
// The same for a file's bytes already in memory; `source` names them in errors.
Gaussians ParseSplatPly(const std::string& data, const std::string& source);

// The header WriteSplatPly writes for n Gaussians with f_rest_count f_rest properties.
std::string SplatPlyHeader(std::int64_t n, int f_rest_count);
// The size in bytes of the file WriteSplatPly would write (the map size this project
// reports, in 10⁶ bytes).
std::uintmax_t SplatPlyFileSize(const Gaussians& gaussians, bool write_f_rest_zeros = false);

}  // namespace mgso::splat
