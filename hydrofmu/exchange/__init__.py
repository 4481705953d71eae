"""Files in and out: TOML read and written with its keys checked (``toml``), results written
whole or not at all (``atomic``), parameter sets, plants and data sheets (``parameter_files``),
PSS/E ``.dyr`` records (``dyr``)."""
