"""The paper's vision estimator (section 5, eq 37-49)."""
