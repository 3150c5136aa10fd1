# Precompiled headers: Eigen, nlohmann/json and GoogleTest take 2-6 s to parse in every
# translation unit that includes them, a large part of the build on two cores. Only headers of
# dependencies are precompiled (ours change too often to be worth it). The property is private:
# nothing of it reaches the installed targets.
option(COORDKIT_PRECOMPILED_HEADERS "Precompile the dependencies' heaviest headers" ON)

function(coordkit_precompile_headers target)
  if(COORDKIT_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
