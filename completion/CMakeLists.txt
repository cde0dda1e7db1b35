# bash completion for the programs, one file per command as bash-completion's loader looks
# them up by name (share/bash-completion/completions/COMMAND).
install(FILES rimud rimuctl rimu-sim rimu-mc rimu-align rimu-cal
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
