// Where a stage of the spatial filter has work: blocks of `width` neighbouring pixels of a row
// (the kernels' lanes), each on or off. Most fields of most frames have few pixels to filter
// (1080p paper-wood: 0-50% of a band's per field), so the stage's planes and noise estimates
// are made only where the passes will read them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mcnr {

class BlockMask {
  public:
    BlockMask() = default;
    // Rows [firstRow, lastRow) and the blocks that cover columns [firstColumn, lastColumn);
    // block b holds columns [b width, (b + 1) width). All off.
    BlockMask(int width, int firstRow, int lastRow, int firstColumn, int lastColumn)
        : width_(width),
          firstRow_(firstRow),
          rows_(std::max(0, lastRow - firstRow)),
          firstBlock_(floorDiv(firstColumn, width)),
          blocks_(std::max(0, floorDiv(lastColumn - 1, width) + 1 - firstBlock_)),
          on_(size_t(rows_) * size_t(blocks_), 0) {}

    // The same blocks on, within another range.
    BlockMask resized(int firstRow, int lastRow, int firstColumn, int lastColumn) const {
        BlockMask out(width_, firstRow, lastRow, firstColumn, lastColumn);
        for (int r = 0; r < out.rows_; ++r)
            for (int c = 0; c < out.blocks_; ++c)
                out.on_[size_t(r) * size_t(out.blocks_) + size_t(c)] =
                    at(out.firstRow_ + r, out.firstBlock_ + c);
        return out;
    }
    void setAll() { std::fill(on_.begin(), on_.end(), 1); }

    int width() const { return width_; }
    int blockOf(int x) const { return floorDiv(x, width_); }
    // Off outside the mask's rows and blocks.
    bool at(int y, int b) const {
        const int r = y - firstRow_, c = b - firstBlock_;
        return r >= 0 && r < rows_ && c >= 0 && c < blocks_ &&
               on_[size_t(r) * size_t(blocks_) + size_t(c)];
    }
    void set(int y, int b) {
        const int r = y - firstRow_, c = b - firstBlock_;
        if (r >= 0 && r < rows_ && c >= 0 && c < blocks_)
            on_[size_t(r) * size_t(blocks_) + size_t(c)] = 1;
    }
    bool any() const { return std::find(on_.begin(), on_.end(), 1) != on_.end(); }

    // On wherever a block within `rows` rows and `columns` pixels of an on block is (within
    // the mask's range).
    BlockMask dilated(int rows, int columns) const {
        if (on_.empty()) return *this;
        const int reach = (columns + width_ - 1) / width_;
        BlockMask across = *this, out = *this;
        // Each row, then each column, by running counts of the on blocks before each.
        std::vector<int> before(size_t(std::max(rows_, blocks_)) + 1);
        auto spread = [&](const uint8_t* in, uint8_t* to, int count, ptrdiff_t step, int by) {
            for (int i = 0; i < count; ++i)
                before[size_t(i) + 1] = before[size_t(i)] + in[i * step];
            for (int i = 0; i < count; ++i)
                to[i * step] = before[size_t(std::min(count, i + by + 1))] >
                               before[size_t(std::max(0, i - by))];
        };
        for (int r = 0; r < rows_; ++r) {
            const size_t row = size_t(r) * size_t(blocks_);
            spread(&on_[row], &across.on_[row], blocks_, 1, reach);
        }
        for (int c = 0; c < blocks_; ++c)
            spread(&across.on_[size_t(c)], &out.on_[size_t(c)], rows_, blocks_, rows);
        return out;
    }
    BlockMask& operator|=(const BlockMask& other) {  // the same shape
        for (size_t i = 0; i < on_.size(); ++i) on_[i] |= other.on_[i];
        return *this;
    }

    // f(x0, x1) for each run of on blocks of row y, as columns clipped to [first, last).
    template <class F>
    void forRuns(int y, int first, int last, F&& f) const {
        const int r = y - firstRow_;
        if (r < 0 || r >= rows_) return;
        const uint8_t* row = &on_[size_t(r) * size_t(blocks_)];
        for (int c = 0; c < blocks_;) {
            if (!row[c]) {
                ++c;
                continue;
            }
            const int start = c;
            while (c < blocks_ && row[c]) ++c;
            const int x0 = std::max(first, (firstBlock_ + start) * width_),
                      x1 = std::min(last, (firstBlock_ + c) * width_);
            if (x0 < x1) f(x0, x1);
        }
    }

  private:
    static int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
    int width_ = 1, firstRow_ = 0, rows_ = 0, firstBlock_ = 0, blocks_ = 0;
    std::vector<uint8_t> on_;
};

}  // namespace mcnr
