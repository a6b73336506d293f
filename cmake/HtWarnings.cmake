# Warnings for project code only (generated LCM code gets none of this).
add_library(ht_warnings INTERFACE)
target_compile_options(ht_warnings INTERFACE -Wall -Wextra $<$<BOOL:${HT_WERROR}>:-Werror>
  $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes -Wmissing-prototypes>
  -Wshadow -Wformat=2 -Wundef)
target_compile_features(ht_warnings INTERFACE c_std_11 cxx_std_17)
