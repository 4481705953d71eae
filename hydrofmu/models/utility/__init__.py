"""The governor-turbine models of PSS/E and PSLF that utilities exchange (HYGOV, HYGOV4,
IEEEG2, IEEEG3, PIDGOV, WPIDHY, WEHGOV, and IEEEG3's turbine), with their own parameters and
meaning."""
