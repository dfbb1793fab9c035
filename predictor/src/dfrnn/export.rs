//! The DF-RNN's weights by module path, and what another framework needs
//! besides them to reproduce its forecasts (`trafficloop export-weights`
//! writes both to a safetensors file; `examples/python/dfrnn_torch.py`
//! reads it).
//!
//! Tensors keep burn's layouts: a `Linear` weight is `[d_in, d_out]`
//! (`y = x W + b`; PyTorch's `nn.Linear` stores its transpose), a `Conv1d`
//! weight `[c_out, c_in, kernel]` (as PyTorch's) with "same" padding.

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;
use serde_json::json;

use super::data::batch::MASKED;
use super::data::features::{AGENT_FEATURES, POINT_FEATURES, RELATION_FEATURES};
use super::forecaster::GROUP_RADIUS_M;
use super::nn::model::DfRnnModel;

/// One parameter tensor of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedParameter {
    /// Module path, e.g. `encoder.conv1.weight`.
    pub name: String,
    /// Dimensions.
    pub shape: Vec<usize>,
    /// Row-major values.
    pub values: Vec<f32>,
}

#[derive(Default)]
struct Collect {
    path: Vec<String>,
    out: Vec<NamedParameter>,
}

impl ModuleVisitor for Collect {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val();
        let shape = t.dims().to_vec();
        let values = t
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("converted to f32");
        self.out.push(NamedParameter {
            name: self.path.join("."),
            shape,
            values,
        });
    }
}

/// Every float parameter of `model`, in the order burn visits them.
pub fn parameters(model: &DfRnnModel) -> Vec<NamedParameter> {
    let mut c = Collect::default();
    model.visit(&mut c);
    c.out
}

/// What the inference computation needs besides the weights and
/// `ModelConfig` (which holds the scales, sizes, lane settings, `dt`,
/// observed and future steps and the smoother): the constants of
/// [`super::data::features`], [`super::forecaster`] and [`super::nn::attention`],
/// as JSON.
pub fn feature_metadata() -> serde_json::Value {
    json!({
        "group_radius_m": GROUP_RADIUS_M,
        "masked_logit": MASKED,
        "agent_features": AGENT_FEATURES,
        "agent_feature_names": ["x", "y", "vx", "vy", "ax", "ay", "t_s", "valid"],
        "point_features": POINT_FEATURES,
        "point_feature_names": [
            "x", "y", "dir_x", "dir_y", "is_intersection", "road", "bike", "sidewalk", "valid"
        ],
        "relation_features": RELATION_FEATURES,
        "lane_kind_one_hot": {"vehicle": "road", "bus": "road", "bike": "bike", "sidewalk": "sidewalk"},
        "linear_weight_layout": "[d_in, d_out], y = x W + b",
        "conv1d_weight_layout": "[c_out, c_in, kernel], same padding",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dfrnn::ModelConfig;

    #[test]
    fn parameters_are_the_records_tensors_by_name_shape_and_value() {
        let cfg = ModelConfig {
            hidden: 16,
            enc_conv_channels: 8,
            map_hidden: 16,
            head_hidden: 16,
            lane_relation: true,
            ..ModelConfig::default()
        };
        let model = cfg.init(&Device::flex());
        let params = parameters(&model);
        let total: usize = params.iter().map(|p| p.values.len()).sum();
        assert_eq!(total, model.num_params());
        for p in &params {
            assert_eq!(
                p.values.len(),
                p.shape.iter().product::<usize>(),
                "{}",
                p.name
            );
        }
        // The same names, shapes and values as burn's own record of the model.
        let bytes = model.clone().into_record().into_bytes().unwrap();
        let reader = burn_pack::Reader::from_bytes(bytes).unwrap();
        let mut record: Vec<(String, Vec<usize>, Vec<f32>)> = reader
            .into_tensors()
            .unwrap()
            .into_iter()
            .map(|t| {
                let (name, _, shape, _, bytes) = t.into_parts().unwrap();
                let values = bytes
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                    .collect();
                (name, shape.to_vec(), values)
            })
            .collect();
        let mut ours: Vec<(String, Vec<usize>, Vec<f32>)> = params
            .into_iter()
            .map(|p| (p.name, p.shape, p.values))
            .collect();
        record.sort_by(|a, b| a.0.cmp(&b.0));
        ours.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(ours, record);
        assert!(
            ours.iter()
                .any(|p| p.0 == "decoder.agent_lane.relation.weight")
        );
        assert!(ours.iter().any(|p| p.0 == "encoder.conv1.weight"));
    }
}
