"""Strip-theory added mass of the shipped body outline, beside Table I."""

from thunnus.hydro.outline import default_body_outline
from thunnus.hydro.strip_theory import derive_hydrodynamics
from thunnus.parameters import default_parameters

outline = default_body_outline()
derived = derive_hydrodynamics(outline, cg_from_nose_m=0.088, strip_end_m=0.85 * outline.length_m)
table = default_parameters()
print(f"m22 {derived.m22_kg:.4f} kg (Table I {table.m22}), m66 {derived.m66_kg_m2:.3g} kg m^2 (Table I {table.m66})")
