# For the header scripts of this folder: hrad_reached(INCLUDE_DIR FILE OUT PROBLEMS) sets OUT to
# every hrad header FILE reaches through its includes by "hrad/..." (the spelling every hrad header
# uses), directly or through other hrad headers, breadth first; PROBLEMS to a line for each
# included header that is not under INCLUDE_DIR.

# The hrad headers a file includes.
function(hrad_includes file out)
  file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]hrad/")
  set(result "")
  foreach(line IN LISTS lines)
    if(line MATCHES "#[ \t]*include[ \t]*[\"<](hrad/[^\">]+)[\">]")
      list(APPEND result "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

function(hrad_reached include_dir file out problems_out)
  hrad_includes("${file}" queue)
  set(seen "")
  set(problems "")
  while(queue)
    list(POP_FRONT queue h)
    if(h IN_LIST seen)
      continue()
    endif()
    list(APPEND seen "${h}")
    if(NOT EXISTS "${include_dir}/${h}")
      string(APPEND problems "\n  ${file} reaches ${h}, which is not in ${include_dir}")
      continue()
    endif()
    hrad_includes("${include_dir}/${h}" more)
    list(APPEND queue ${more})
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
  set(${problems_out} "${problems}" PARENT_SCOPE)
endfunction()
