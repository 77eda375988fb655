// BlockMask (denoise/block_mask.h): where the spatial stage works, against plain definitions.
#include <catch2/catch.hpp>
#include <vector>

#include "denoise/block_mask.h"

using namespace mcnr;

TEST_CASE("a block mask's dilation is every block within reach of an on block", "[mask]") {
    // Blocks of 4 columns over columns [-6, 37) (blocks -2 to 9) and rows [-3, 11); some on
    // at the edges of the range and inside.
    BlockMask m(4, -3, 11, -6, 37);
    const std::vector<std::pair<int, int>> on = {{-3, -2}, {4, 3}, {10, 9}, {5, 4}};
    for (auto [y, b] : on) m.set(y, b);
    m.set(20, 3);  // outside the range: ignored
    CHECK(!m.at(20, 3));
    CHECK(!m.at(0, 10));
    for (int rows : {0, 1, 3})
        for (int columns : {0, 1, 4, 5, 9}) {
            const BlockMask d = m.dilated(rows, columns);
            const int reach = (columns + 3) / 4;
            for (int y = -5; y < 13; ++y)
                for (int b = -4; b < 12; ++b) {
                    bool near = false;
                    for (auto [oy, ob] : on)
                        near |= std::abs(y - oy) <= rows && std::abs(b - ob) <= reach;
                    const bool inside = y >= -3 && y < 11 && b >= -2 && b <= 9;
                    INFO("rows " << rows << ", columns " << columns << ", at " << y << ", " << b);
                    CHECK(d.at(y, b) == (near && inside));
                }
        }
}

TEST_CASE("a block mask's runs and resizing keep its blocks", "[mask]") {
    BlockMask m(4, 0, 3, -6, 30);  // blocks -2 to 7
    for (int b : {-2, -1, 2, 3, 4, 7}) m.set(1, b);
    std::vector<std::pair<int, int>> runs;
    m.forRuns(1, -6, 30, [&](int x0, int x1) { runs.emplace_back(x0, x1); });
    CHECK(runs == std::vector<std::pair<int, int>>{{-6, 0}, {8, 20}, {28, 30}});
    runs.clear();
    m.forRuns(0, -6, 30, [&](int x0, int x1) { runs.emplace_back(x0, x1); });
    CHECK(runs.empty());
    CHECK(m.any());
    const BlockMask r = m.resized(-1, 2, 0, 12);  // blocks 0 to 2, rows -1 to 1
    for (int y = -2; y < 4; ++y)
        for (int b = -3; b < 9; ++b) CHECK(r.at(y, b) == (y == 1 && b == 2));
    BlockMask all(4, 0, 2, 0, 9);
    CHECK(!all.any());
    all.setAll();
    for (int b = 0; b < 3; ++b) CHECK((all.at(0, b) && all.at(1, b)));
    CHECK(BlockMask().dilated(2, 2).any() == false);
}
