# The stand-alone tools' one random number generator (xoshiro256**, SplitMix64 seeding, the
# uniform and normal transforms), header-only so rimu-sim and rimu-mc share it without either
# depending on the other.
add_library(rimu_random INTERFACE)
target_include_directories(rimu_random INTERFACE ${PROJECT_SOURCE_DIR})
