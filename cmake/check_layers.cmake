# The one-way rule of the code, checked at build time (the `ortamp_layers` target, which every
# library waits for): scenes -> sim -> agents/baselines -> bench. Inside sim/ the stages are
# common < model < physics < motion < task; a stage's sources include only their own stage and
# the ones below (their tests, in sim/STAGE/test/, may use any stage). Nothing in sim/,
# baselines/ or bench/ includes LibTorch, and nothing in agents/ or baselines/ includes bench/.
# Usage: cmake -DROOT=<source dir> [-DSTAMP=<file written on success>] -P check_layers.cmake
# Prints one line per violation, "<file>: includes <header> (<rule>)", and fails.
cmake_minimum_required(VERSION 3.22)
if(NOT ROOT)
  message(FATAL_ERROR "check_layers.cmake: pass -DROOT=<source dir>")
endif()
get_filename_component(ROOT "${ROOT}" ABSOLUTE)
set(stages common model physics motion task)
set(problems "")

file(GLOB loose RELATIVE ${ROOT} ${ROOT}/sim/*.h ${ROOT}/sim/*.cc)
foreach(f IN LISTS loose)
  list(APPEND problems "${f}: lies in sim/ itself (it belongs in a stage folder)")
endforeach()

# check(FILE RULE FORBIDDEN_REGEX): every #include line of FILE matching the regex is a problem.
function(check file rule forbidden)
  file(STRINGS ${ROOT}/${file} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line IN LISTS lines)
    if(line MATCHES "#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
      set(header ${CMAKE_MATCH_1})
      if(header MATCHES "${forbidden}")
        set(problems "${problems};${file}: includes ${header} (${rule})" PARENT_SCOPE)
      endif()
    endif()
  endforeach()
endfunction()

set(torch "^(torch|ATen|c10)/")
set(index 0)
foreach(stage IN LISTS stages)
  # The stages above this one, as an alternation for the regex.
  math(EXPR next "${index} + 1")
  set(above "")
  list(LENGTH stages count)
  if(next LESS count)
    list(SUBLIST stages ${next} -1 above)
  endif()
  list(JOIN above "|" above_re)
  list(JOIN above ", " above_text)
  file(GLOB sources RELATIVE ${ROOT} ${ROOT}/sim/${stage}/*.h ${ROOT}/sim/${stage}/*.cc)
  foreach(f IN LISTS sources)
    if(above_re)
      check(${f} "sim/${stage} sits below ${above_text}" "^sim/(${above_re})/")
    endif()
    check(${f} "sim/ knows no agent, baseline or bench" "^(agents|baselines|bench|python)/")
    check(${f} "LibTorch stays in the learned agents" "${torch}")
  endforeach()
  set(index ${next})
endforeach()

file(GLOB_RECURSE agent_sources RELATIVE ${ROOT} ${ROOT}/agents/*.h ${ROOT}/agents/*.cc)
file(GLOB_RECURSE baseline_sources RELATIVE ${ROOT} ${ROOT}/baselines/*.h ${ROOT}/baselines/*.cc)
file(GLOB_RECURSE bench_sources RELATIVE ${ROOT} ${ROOT}/bench/*.h ${ROOT}/bench/*.cc)
foreach(f IN LISTS agent_sources baseline_sources)
  check(${f} "agents and baselines know no bench" "^(bench|python)/")
endforeach()
foreach(f IN LISTS baseline_sources bench_sources)
  check(${f} "LibTorch stays in the learned agents" "${torch}")
endforeach()

list(FILTER problems EXCLUDE REGEX "^$")
if(problems)
  list(LENGTH problems count)
  list(JOIN problems "\n" text)
  message(NOTICE "${text}")  # NOTICE: one line each, unwrapped
  message(FATAL_ERROR "check_layers: ${count} include(s) against the one-way rule")
endif()
if(STAMP)
  file(WRITE ${STAMP} "layers ok\n")
endif()
