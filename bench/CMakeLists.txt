# Each area owns one bench/<area>.cmake that adds its benchmark programs (JSON on stdout).
file(GLOB fogbot_bench_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${fogbot_bench_parts})
  include(${part})
endforeach()
