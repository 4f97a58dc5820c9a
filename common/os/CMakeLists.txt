# ercs_os: the operating-system edge shared by the processes (file reads,
# descriptor ownership, child processes). Kept out of ercs_common so that the
# core stays pure.
add_library(ercs_os file.cc subprocess.cc)
ercs_include_root(ercs_os common/os)
target_link_libraries(ercs_os PUBLIC ercs_common)
