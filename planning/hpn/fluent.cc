#include "planning/hpn/fluent.h"

#include <functional>
#include <ostream>
#include <stdexcept>
#include <typeinfo>

namespace pickplace::planning::hpn {

bool FluentBase::Entails(const Fluent& /*other*/) const { return false; }

bool FluentBase::Contradicts(const Fluent& /*other*/) const { return false; }

bool FluentBase::Equals(const FluentBase& other) const { return Name() == other.Name(); }

Fluent::Fluent(std::shared_ptr<const FluentBase> impl) : impl_(std::move(impl)) {
  if (impl_ == nullptr) throw std::invalid_argument("hpn::Fluent: null fluent");
  name_ = impl_->Name();
  const FluentBase& kind = *impl_;
  hash_ = std::hash<std::string>()(name_) ^ (typeid(kind).hash_code() * 0x9e3779b97f4a7c15ULL);
}

bool Fluent::Entails(const Fluent& other) const { return *this == other || impl_->Entails(other); }

bool Fluent::Contradicts(const Fluent& other) const {
  return impl_->Contradicts(other) || other.impl_->Contradicts(*this);
}

bool operator==(const Fluent& a, const Fluent& b) {
  if (a.impl_ == b.impl_) return true;
  if (a.hash_ != b.hash_ || a.name_ != b.name_) return false;
  const FluentBase &ka = *a.impl_, &kb = *b.impl_;
  if (typeid(ka) != typeid(kb)) return false;
  return ka.Equals(kb);
}

bool operator<(const Fluent& a, const Fluent& b) {
  if (a.name_ != b.name_) return a.name_ < b.name_;
  const FluentBase &ka = *a.impl_, &kb = *b.impl_;
  return typeid(ka).before(typeid(kb));
}

std::ostream& operator<<(std::ostream& out, const Fluent& fluent) { return out << fluent.Name(); }

bool NotFluent::Entails(const Fluent& other) const {
  const NotFluent* other_not = other.As<NotFluent>();
  // ¬f ⊨ ¬g  iff  g ⊨ f.
  return other_not != nullptr && other_not->inner_.Entails(inner_);
}

bool NotFluent::Contradicts(const Fluent& other) const {
  // ¬f ∧ g is impossible when g ⊨ f.
  return other.Entails(inner_);
}

bool NotFluent::Equals(const FluentBase& other) const {
  return inner_ == static_cast<const NotFluent&>(other).inner_;
}

Fluent Not(const Fluent& fluent) {
  if (const NotFluent* negated = fluent.As<NotFluent>()) return negated->inner();
  return Fluent::Make<NotFluent>(fluent);
}

}  // namespace pickplace::planning::hpn
