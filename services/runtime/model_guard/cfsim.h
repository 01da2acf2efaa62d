/* Found before the IDL-generated cfsim.h by every model library (cfsim_model_library): the DDS
 * sample types belong in the service adapters, the models take plain structs. */
#error "model code must not include DDS (the IDL types, cfsim.h): put it in the service adapter"
