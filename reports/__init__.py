"""Reports: composes derivations (``derive``) and simulations (``numerics``) into command-line
results, scenes (figures, tables) and LaTeX. Owns no physics."""
