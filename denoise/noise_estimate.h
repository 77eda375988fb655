// The noise of a rendered frame, estimated from that frame alone: the variance among a pixel's
// neighbours with the same transformation number. Signal that varies inside the neighbourhood
// (texture, the shape of a highlight) counts as noise, so this is an upper bound where the
// image is not flat. The spatial filter and the supersampling share it.
#pragma once

#include <array>
#include <span>

#include "denoise/block_mask.h"
#include "denoise/frame.h"

namespace mcnr {

// The variance of one noisy pixel value of `field` at (x, y), per channel, among the
// (2 radius + 1)^2 neighbours with the pixel's transformation number (all neighbours when
// fewer than 4 share it).
glm::vec3 localVariance(const Frame& frame, const Image3& field, int x, int y, int radius);

// The variance between the samples of a pixel on an id boundary (coverage < 1, or a 3x3
// neighbour with another id) that comes from their seeing different objects: c (1 - c) |a - b|^2
// per channel, with a and b the means of the neighbours of the pixel's id and of the others,
// and c its coverage as estimated from `spp` samples, (hits + 1/2) / (spp + 1), so that a pixel
// whose few samples all hit one side still counts as mixed. Zero off the boundaries. This is
// per sample, not per pixel mean: it does not shrink with spp.
glm::vec3 betweenIdVariance(const Frame& frame, const Image3& field, int x, int y, int radius,
                            int spp);

// The noise variance of one pixel value of field k at (x, y), per channel. Where the renderer
// kept each pixel's variance (Frame::fieldVariance, from 2 or more samples), the mean of those
// over the same neighbours as localVariance(), shared out among R, G and B as
// localVariance() shares its own: texture is not mistaken for noise. Elsewhere
// localVariance().
glm::vec3 pixelNoise(const Frame& frame, int k, int x, int y, int radius);

// pixelNoise() of every pixel of every field, 16 pixels at a time, to within rounding:
// pixelNoise() is the plain definition it is tested against.
std::array<Image3, kFieldCount> pixelNoises(const Frame& frame, int radius);
// The same for rows [firstRow, lastRow) only, row firstRow first: the same values, with planes
// for those rows rather than the frame (at 1920x1080 the whole frame's took 0.25 GiB).
std::array<Image3, kFieldCount> pixelNoises(const Frame& frame, int radius, int firstRow,
                                            int lastRow);
// The same where need[k] (one mask per field, of simd::kLanes columns a block, its row 0 the
// frame's row firstRow) has a block on: the values of the frame's estimate there, and zero
// elsewhere (an empty plane for a field whose mask has no block on).
std::array<Image3, kFieldCount> pixelNoises(const Frame& frame, int radius, int firstRow,
                                            int lastRow, std::span<const BlockMask> need);

}  // namespace mcnr
