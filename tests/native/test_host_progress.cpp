#include <gtest/gtest.h>

#include <string>

#include "host/progress.hpp"

// A video header can under-count its frames: the line must not pass 100%.
TEST(Progress, AnUnderestimatedTotalGrowsWithTheWork) {
    testing::internal::CaptureStderr();
    {
        mp::Progress p("face: tracking", 20);
        for (int i = 0; i < 25; ++i) p.advance();
    }
    const std::string out = testing::internal::GetCapturedStderr();
    EXPECT_NE(out.find("face: tracking: 20/20 (100%)"), std::string::npos) << out;
    EXPECT_NE(out.find("face: tracking: 25/25 (100%)"), std::string::npos) << out;
    EXPECT_EQ(out.find("25/20"), std::string::npos) << out;
}

TEST(Progress, AKnownTotalEndsAtItsCount) {
    testing::internal::CaptureStderr();
    {
        mp::Progress p("aam eval", 3);
        p.advance(2);
        p.advance();
    }
    const std::string out = testing::internal::GetCapturedStderr();
    EXPECT_NE(out.find("aam eval: 3/3 (100%)"), std::string::npos) << out;
    EXPECT_EQ(out.find("aam eval: 4/"), std::string::npos) << out;
}
