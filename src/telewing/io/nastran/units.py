"""Unit factors of the deck: SI -> mm, tonne, s, N, MPa."""

#: SI -> deck unit factors (mm, t, s, N, MPa).
MM_PER_M = 1.0e3
MPA_PER_PA = 1.0e-6
TMM3_PER_KGM3 = 1.0e-12
MM2_PER_M2 = 1.0e6
#: A point mass: mass [t per kg] and moment of inertia [t mm^2 per kg m^2].
T_PER_KG = 1.0e-3
TMM2_PER_KGM2 = 1.0e3
