"""The suspension model.

* Components and their assembly: the air spring with its A_s(z), V_s(z) laws or a measured table,
  reservoir, pipes, load (:mod:`.components`); the vehicle parts, wheel, damper, stops and
  levelling valve (:mod:`.vehicle`); the :class:`Suspension` and its static operating point
  (:mod:`.suspension`), its air as a network of chambers and connections (:mod:`.network`; their keys as named
  parameters: :mod:`.network_parameters`; a supply and the atmosphere as boundary nodes in the core:
  :mod:`.nodes`), its
  sealed force-height curve (:mod:`.static`), and its one parameter space, each named parameter
  with its value, unit, bounds and scale, for fit, sweep and design (:mod:`.parameters`).
* The one model core (:mod:`.core`): a vectorised right-hand side with its analytic Jacobian,
  assembled from the rigs (:mod:`.rigs`: mass rig, stiffness rig, quarter car, the ports rig that
  drives each spring of a network through its own states), the springs' heights and unit forces
  (:mod:`.spring_units`), the spring's
  geometry (:mod:`.geometry`), the chambers' and connections' laws, the force elements beside the
  spring (:mod:`.force_elements`: damper, stops) and the levelling valve's equations
  (:mod:`.levelling_valve`, compiled in :mod:`.levelling_kernel`); its compiled form for the time-marching engine (:mod:`.compiled`,
  assembled in :mod:`.assembly` with the excitations' kernels in :mod:`.excitation_kernels`, its work arrays on the stack in :mod:`.stack_arrays`, numba's cache
  of it kept coherent with its kernels by :mod:`.jit_cache`). The
  problem an engine solves, designs on a rig with their cores
  built once (:mod:`.problem`).
* The linear layer: the paper's closed forms, eqs. 21-40, as pure vectorised functions
  (:mod:`.closed_forms`); the one linear system type of every rig, ``LinearSystem``, with poles,
  damp, frequency response and scipy's LTI, returned by the core's linearization for any laws
  (:mod:`.linearize`); the paper's quantities of one suspension as a view over them
  (:mod:`.linear`: ``LinearModel``); the linear quarter car (:mod:`.linear_quarter_car`) and every
  pipe's linear model as one result, ``airspring linear``'s (:mod:`.linear_result`); the
  three-element equivalent of the dynamic stiffness (:mod:`.three_element`); the linear half
  car and full car on today's corners (:mod:`.vehicle_linear`), their spring units, one per unlinked
  corner or one per group of linked corners (:mod:`.vehicle_units`), and the one network of linked
  quarter-car corners (:mod:`.corner_group`); the nonlinear half car and full car, each corner
  group's whole model core on the ports rig under one rigid body (:mod:`.vehicle_nonlinear`), its
  right-hand side and Jacobian as one compiled call (:mod:`.vehicle_kernel`), and its levelling valves
  per axle (:mod:`.axle_levelling`).

Where a run leaves the model's validity (pipe-flow regime, thermal regime, stroke) is the
diagnostics' room, :mod:`airspring.diagnostics`."""
