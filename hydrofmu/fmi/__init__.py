"""The thin, generic FMI layer: any registered model becomes a pythonfmu co-simulation slave."""
