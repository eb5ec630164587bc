# Verification studies (reports) are added here by the BEM, dynamics and hydro issues.
