# Runs an ar MRI script that merges archives into one, then indexes it:
#   cmake -DAR=ar -DRANLIB=ranlib -DMRI=script.mri -DOUT=libsylva.a -P merge_archives.cmake
# The script CREATEs ${OUT}.tmp, which replaces OUT only when whole.
file(REMOVE "${OUT}.tmp")
file(STRINGS "${MRI}" lines)
foreach(line IN LISTS lines)
  # MRI takes names up to the first blank, comma or parenthesis.
  if(line MATCHES "^(CREATE|ADDLIB) (.*)$" AND CMAKE_MATCH_2 MATCHES "[ \t,()+;]")
    message(FATAL_ERROR "ar -M cannot take this path: ${CMAKE_MATCH_2}")
  endif()
endforeach()
execute_process(COMMAND "${AR}" -M INPUT_FILE "${MRI}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(REMOVE "${OUT}.tmp")
  message(FATAL_ERROR "${AR} -M < ${MRI} failed (${rc})")
endif()
execute_process(COMMAND "${RANLIB}" "${OUT}.tmp" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(REMOVE "${OUT}.tmp")
  message(FATAL_ERROR "${RANLIB} ${OUT}.tmp failed (${rc})")
endif()
file(RENAME "${OUT}.tmp" "${OUT}")
