/* Found before Cyclone's own dds/dds.h by every model library (cfsim_model_library): the model
 * parts are pure C over plain structs, the same in a distributed run, a fused one and on a
 * device, so DDS belongs in their service adapters only. */
#error "model code must not include DDS (dds/dds.h): put it in the service adapter"
