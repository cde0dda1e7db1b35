# Stand-alone programs (rimu-align, rimu-cal, rimu-mc, rimuctl, rimu-sim), each with its library, and the
# random generator rimu-sim and rimu-mc share.
add_subdirectory(random)
add_subdirectory(align)
add_subdirectory(cal)
add_subdirectory(mc)
add_subdirectory(rimuctl)
add_subdirectory(sim)
