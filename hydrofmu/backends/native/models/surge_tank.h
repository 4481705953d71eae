/*
 * What every model of a turbine behind a surge chamber shares
 * (hydrofmu/models/conduits/surge_tank.py, SurgeChamberPlantParameters): the tank's bottom
 * below its top.
 */
#ifndef HYDROFMU_SURGE_TANK_H
#define HYDROFMU_SURGE_TANK_H

#include "config.h"
#include "hydrofmu_model.h"

/* SurgeChamberPlantParameters.check_consistency: tank_bottom < tank_top. */
static inline int hf_check_tank_limits(HfInstance *instance, double bottom, double top) {
    char low[HF_REPR_SIZE], high[HF_REPR_SIZE];
    if (bottom < top) return 0;
    hf_repr(bottom, low);
    hf_repr(top, high);
    return hf_error(instance, "%s: tank_bottom = %s pu must be below tank_top = %s pu", HF_LABEL,
                    low, high);
}

#endif
