# Warnings as an INTERFACE target, linked PRIVATE by every fogbot target.
add_library(fogbot_warnings INTERFACE)
add_library(fogbot::warnings ALIAS fogbot_warnings)
target_compile_options(fogbot_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wpedantic -Wnon-virtual-dtor -Wold-style-cast
  $<$<BOOL:${FOGBOT_WERROR}>:-Werror>)
