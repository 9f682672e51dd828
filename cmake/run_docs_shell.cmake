# cmake -DSCRIPT=<block.sh> -DWORK=<dir> -DEXAMPLES=<source>/examples -DPATH_DIRS=<dirs>
#       -P run_docs_shell.cmake
# Runs a documentation shell block (cmake/BatdeckDocsExamples.cmake) the way a user would type
# it: in a fresh folder holding a link `examples` to the source tree's examples/, with the
# built tools first on PATH, under `bash -eu -o pipefail` (the first failing command fails).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(CREATE_LINK "${EXAMPLES}" "${WORK}/examples" SYMBOLIC)
string(REPLACE ";" ":" path_dirs "${PATH_DIRS}")
set(ENV{PATH} "${path_dirs}:$ENV{PATH}")
execute_process(COMMAND bash -eu -o pipefail "${SCRIPT}" WORKING_DIRECTORY "${WORK}"
    RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${SCRIPT} failed (exit ${rc}) in ${WORK}")
endif()
