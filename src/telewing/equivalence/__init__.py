"""Rod-element contact equivalence (docs/method.md §4-6).

Modules, in pipeline order:

- :mod:`.rods`: the rod set of an interface from (E, h, alpha), the equivalent model's mesh.
- :mod:`.fitness`: the fitness criteria on the focus nodes (default ``relative_error``
  1 - |u_equal - u_exact| / |u_exact|; the article's cosine as an option).
- :mod:`.fast`: fitness evaluation without refactoring the model (interface Schur complement).
- :mod:`.pso`: global-best particle swarm optimisation (vectorised, seeded).
- :mod:`.identify`: identification of (E, h, alpha) by the swarm.
- :mod:`.correlation`: MAC, one-to-one mode pairing, frequency errors, static error map.
- :mod:`.sensitivity`: fitness over (h, alpha) and over E.
- :mod:`.wing`: the telescopic wing's rod model at any extension, its identification against
  the contact reference and the correlation.
"""
