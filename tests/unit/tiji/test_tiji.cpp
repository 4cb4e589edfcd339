#include <gtest/gtest.h>
TEST(Tiji, Placeholder) {}
