# Hardens lcm-gen's C++ decoders of strings: lcm-gen checks a string's length prefix only
# against the bytes left, then assigns length - 1 characters, so a length of 0 or below throws
# from std::string::assign and INT32_MIN overflows (undefined behaviour, found by fuzzing:
# test/fuzz/crashes/fault_log). Every such check also refuses lengths <= 0, so the decoder
# returns -1 as for any other malformed message.
# Usage: cmake -DDIR=<folder of the generated .hpp> -P harden_cpp.cmake
file(GLOB headers ${DIR}/*.hpp)
foreach(h ${headers})
  file(READ ${h} text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]+_len(__)?) > maxlen - pos\\) return -1;"
                       "if(\\1 <= 0 || \\1 > maxlen - pos) return -1;" hardened "${text}")
  # Every string read must be behind a hardened check (lcm-gen's output changing would
  # otherwise silently undo this).
  string(REGEX MATCHALL "_len(__)? *- *1\\)" reads "${hardened}")
  string(REGEX MATCHALL "<= 0 \\|\\| __" checks "${hardened}")
  list(LENGTH reads n_reads)
  list(LENGTH checks n_checks)
  if(NOT n_reads EQUAL n_checks)
    message(FATAL_ERROR "${h}: ${n_reads} string reads but ${n_checks} hardened length checks")
  endif()
  if(NOT hardened STREQUAL text)
    file(WRITE ${h} "${hardened}")
  endif()
endforeach()
