# Stand-alone programs (rimu-align, rimu-mc, rimuctl, rimu-sim), each with its library.
add_subdirectory(align)
add_subdirectory(mc)
add_subdirectory(rimuctl)
add_subdirectory(sim)
