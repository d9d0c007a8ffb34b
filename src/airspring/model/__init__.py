"""The suspension model: the components (air spring with its A_s(z), V_s(z) laws or a measured
table, reservoir, pipes, load; :mod:`.components`), their assembly into a :class:`Suspension`
(:mod:`.suspension`) and the linear model of Nieto et al. (2008), eqs. 21-40, with stiffness
terms, modes and the transition frequency (:mod:`.linear`)."""
