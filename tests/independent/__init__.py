"""Independent references: the paper's models written afresh, sharing no code with
``hydrofmu.models``, ``hydrofmu.plant`` or the harness (physical units where the paper gives
physical data; another method where one exists). The tests compare the FMUs with them."""
